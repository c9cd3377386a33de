"""The time for 10,000 schema-2 records with their labels, projected from measured runs.

Run ``python benchmarks/generation_projection.py [--records 1000] [--batch 0 8]
[--workers 0]``.

For each ``--batch`` (``executor.batch``: 0 is the single-record kernel, every
simulation alone; k > 0 integrates the runs of k records a task together,
:mod:`sim.batch`), one run of :func:`datasets.generate.generate` on the default dataset
(``configs/dataset/default.yaml``: schema 2's effects and 50 units, the contribution
labels and each record's healthy reference, records of 1.6 s) with ``--records``
records, ``executor=local`` over ``--workers`` processes (0: every allowed core), into
a fresh temporary output. Each run is a process of its own, so that its peak memory is
its own: the peak resident set of its largest worker (``ru_maxrss`` of the waited-for
children, which includes the pages a forked worker shares with its parent) and of the
parent, which assembles the HDF5 file.

Printed per side: the records, the simulations, the wall-clock seconds of the whole
``generate`` call (compile or cache load, pool start, simulation, part files, HDF5
assembly, figure), records per second, the 10,000-record projection (linear in the
records: the records are independent and the assembly's share is small), the ratio to
the single-record side, and the peak memory. One run a side: the median-of-repeats
ratio on one core is ``benchmarks/batch_speed.py``'s.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PROJECTED = 10_000


def one_side(records: int, batch: int, workers: int) -> dict:
    """One generation run in this process; its measurements."""
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    import h5py
    from hydra import compose, initialize_config_dir

    from datasets.generate import generate
    from datasets.schema import load_config
    from sim.config_files import config_dir

    with tempfile.TemporaryDirectory() as tmp:
        output = Path(tmp) / "projection.h5"
        with initialize_config_dir(config_dir=str(config_dir()), version_base="1.3"):
            cfg = compose("generate", overrides=[
                "dataset=default", f"dataset.n_records={records}", "executor=local",
                f"executor.workers={workers}", f"executor.batch={batch}",
                "executor.progress=false", f"dataset.output={output}"])
        config = load_config(cfg)
        start = time.perf_counter()
        summary = generate(config)
        wall = time.perf_counter() - start
        with h5py.File(output, "r") as f:
            simulations = int(f["records/simulations"][:].sum())
    worker = resource.getrusage(resource.RUSAGE_CHILDREN)
    parent = resource.getrusage(resource.RUSAGE_SELF)
    return {"batch": batch, "records": summary.written, "failed": len(summary.failures),
            "simulations": simulations, "wall": wall,
            "workers": config.executor.n_workers,
            "worker_cpu": worker.ru_utime + worker.ru_stime,
            "worker_peak_mib": worker.ru_maxrss / 1024,  # Linux: KiB
            "parent_peak_mib": parent.ru_maxrss / 1024}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--records", type=int, default=1000)
    parser.add_argument("--batch", type=int, nargs="+", default=[0, 8])
    parser.add_argument("--workers", type=int, default=0, help="0: every allowed core")
    parser.add_argument("--one", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.records < 1 or args.workers < 0 or min(args.batch) < 0:
        parser.error("--records >= 1; --workers >= 0; --batch: integers >= 0")
    if args.one:
        print(json.dumps(one_side(args.records, args.batch[0], args.workers)))
        return 0
    rows = []
    for batch in args.batch:
        print(f"executor.batch={batch}: {args.records} records ...", flush=True)
        done = subprocess.run(
            [sys.executable, __file__, "--one", "--records", str(args.records),
             "--batch", str(batch), "--workers", str(args.workers)],
            capture_output=True, text=True, check=False, env=os.environ.copy())
        if done.returncode:
            raise SystemExit(done.stderr[-4000:])
        rows.append(json.loads(done.stdout.strip().splitlines()[-1]))
        print(f"  {json.dumps(rows[-1])}", flush=True)  # survives an interrupted run
    cores = rows[0]["workers"]
    print(f"\n{args.records} default-dataset records with their labels, {cores} worker(s), "
          f"one run a side\n")
    print("| path | records | simulations | wall s | records / s | "
          f"{PROJECTED:,} records, projected | x single-record | peak memory per worker |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    base = next((r for r in rows if r["batch"] == 0), rows[0])
    for r in rows:
        name = ("single-record kernel" if r["batch"] == 0
                else f"batched, {r['batch']} records a task")
        rate = r["records"] / r["wall"]
        hours = PROJECTED / rate / 3600
        print(f"| {name} | {r['records']} | {r['simulations']} | {r['wall']:.0f} | "
              f"{rate:.2f} | {hours:.2f} h | {base['wall'] / r['wall']:.2f} | "
              f"{r['worker_peak_mib']:.0f} MiB |")
        if r["failed"]:
            print(f"  ({r['failed']} records failed)")
    print(f"\nparent (HDF5 assembly) peak memory: "
          f"{max(r['parent_peak_mib'] for r in rows):.0f} MiB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
