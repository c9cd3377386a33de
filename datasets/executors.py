"""Executors: run :func:`datasets.worker.simulate_records` over record indices.

Each task is a chunk of ``executor.batch`` records, whose runs the worker integrates
together (:mod:`sim.batch`; a batched record equals a lone one bit for bit, so the
records do not depend on the chunking); ``executor.batch = 0`` runs every simulation
alone, through the single-record kernel, one record a task. Each executor yields one
result per index, in completion order, and never raises for a record: a failed
simulation, or a worker that died, comes back as ``{"index": i, "error": reason}`` for
the caller to retry.

- ``serial``: this process.
- ``local``: a process pool over the machine's cores (the default). On Linux
  the workers are forked after this process has compiled the model, so they
  start with its machine code and compile nothing.
- ``dask``: a Dask cluster, at ``executor.address`` (a scheduler started by
  ``dask scheduler``, or by dask-jobqueue on SLURM/PBS, see docs/DATASET.md), or a
  LocalCluster of ``executor.workers`` processes. Each Dask worker compiles
  the model once, into a numba cache directory of its own.
"""

from __future__ import annotations

import math
import multiprocessing
import sys
from collections.abc import Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool

from .worker import prepare_process, simulate_records, warm_up


def chunks(indices: Iterable[int], size: int, workers: int = 1) -> list[list[int]]:
    """Consecutive chunks of at most ``size`` indices, at least one for each worker."""
    indices = list(indices)
    size = max(1, min(size, math.ceil(len(indices) / max(workers, 1))))
    return [indices[k:k + size] for k in range(0, len(indices), size)]


def task(resolved: dict, chunk: list[int], batch: int) -> list[dict]:
    """One task: a chunk of records, their runs batched (``batch`` 0: each run alone)."""
    return simulate_records(resolved, chunk, batched=batch > 0)


def run_serial(resolved: dict, indices: Iterable[int], batch: int = 1) -> Iterator[dict]:
    for chunk in chunks(indices, batch):
        yield from task(resolved, chunk, batch)


def run_local(resolved: dict, indices: Iterable[int], workers: int,
              batch: int = 1) -> Iterator[dict]:
    indices = list(indices)
    if sys.platform.startswith("linux"):
        warm_up()  # forked workers inherit the compiled model
        context = multiprocessing.get_context("fork")
    else:
        context = multiprocessing.get_context("spawn")
    unfinished = []
    with ProcessPoolExecutor(max_workers=workers, mp_context=context,
                             initializer=prepare_process) as pool:
        futures = {pool.submit(task, resolved, chunk, batch): chunk
                   for chunk in chunks(indices, batch, workers)}
        try:
            for future in as_completed(futures):
                try:
                    yield from future.result()
                except BrokenProcessPool:
                    unfinished.extend(futures[future])
        finally:  # the caller stopped (a full disk, Ctrl-C): run no more of its records
            pool.shutdown(wait=True, cancel_futures=True)
    # A worker died and took the pool's pending records with it: run those one by
    # one, each in a pool of its own, so that only the record that kills its
    # worker is blamed.
    for index in sorted(unfinished):
        with ProcessPoolExecutor(max_workers=1, mp_context=context,
                                 initializer=prepare_process) as pool:
            try:
                yield pool.submit(task, resolved, [index], batch).result()[0]
            except BrokenProcessPool as err:
                yield {"index": index, "error": f"worker died: {err!r}"}


def run_dask(resolved: dict, indices: Iterable[int], workers: int,
             address: str | None, batch: int = 1) -> Iterator[dict]:
    try:
        from dask.distributed import Client, LocalCluster
        from dask.distributed import as_completed as dask_completed
    except ImportError as err:  # pragma: no cover - dask is an optional extra
        raise RuntimeError("executor.kind=dask needs dask.distributed: "
                           "pip install 'planet-bearing-ias[dask]'") from err
    indices = list(indices)
    cluster = None
    if address is None:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    else:
        client = Client(address)
    try:
        shared = client.scatter(resolved, broadcast=True)
        parts = chunks(indices, batch, workers)
        futures = client.map(task, [shared] * len(parts), parts, [batch] * len(parts),
                             pure=False)
        chunk_of = {f.key: c for f, c in zip(futures, parts, strict=True)}
        for future in dask_completed(futures):
            try:
                yield from future.result()
            except Exception as err:  # KilledWorker and the like
                for index in chunk_of[future.key]:
                    yield {"index": index, "error": f"worker died: {err!r}"}
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def run(executor, resolved: dict, indices: Iterable[int]) -> Iterator[dict]:
    """Dispatch on an :class:`datasets.schema.ExecutorConfig`."""
    if executor.kind == "serial":
        return run_serial(resolved, indices, executor.batch)
    if executor.kind == "local":
        return run_local(resolved, indices, executor.n_workers, executor.batch)
    return run_dask(resolved, indices, executor.n_workers, executor.address, executor.batch)
