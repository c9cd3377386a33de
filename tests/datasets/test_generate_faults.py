"""The generator under faults beyond a killed process: a second generator on the same
output, a full disk during the records and during the assembly, a lost Dask worker.

Each ends cleanly: nothing acknowledged is lost, no half-written file is left where a
finished one is expected, and the rerun gives the uninterrupted run's file.
"""

import errno
import os
import resource
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import datasets.store
from datasets.generate import generate
from datasets.output_lock import OutputLock, OutputLocked, lock_path
from datasets.store import StoreError
from tests.datasets.test_generate import REPO, TINY, assert_same_records, config, read


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted run's records."""
    tmp = tmp_path_factory.mktemp("uninterrupted")
    summary = generate(config(tmp, "d.h5", "executor=serial"))
    assert summary.written == 5 and not summary.failures
    return {"records": read(summary.output), "bytes": summary.output.stat().st_size}


def leftovers(folder):
    """Temporary files a write left behind."""
    return sorted(p.name for p in folder.rglob("*.tmp"))


def cli(out, tmp_path, *overrides):
    return [sys.executable, "-m", "datasets.generate", *TINY, "executor=serial",
            "executor.batch=1", f"dataset.output={out}", f"hydra.run.dir={tmp_path / 'run'}",
            *overrides]


def test_a_second_generator_is_refused_naming_the_first_and_a_killed_one_frees_it(
        reference, tmp_path):
    out = tmp_path / "d.h5"
    first = subprocess.Popen(cli(out, tmp_path), cwd=REPO, stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL)
    parts = tmp_path / "d.h5.parts"
    deadline = time.time() + 120
    while time.time() < deadline and not list(parts.glob("*.npz")):
        time.sleep(0.05)
    # Paused mid-run, so it cannot finish (and free its lock) while the second is refused.
    os.kill(first.pid, signal.SIGSTOP)
    try:
        assert first.poll() is None, "the first generator ended before it could be paused"
        with pytest.raises(OutputLocked, match=rf"process {first.pid} on .*dataset.output"):
            generate(config(tmp_path, "d.h5", "executor=serial"))
        second = subprocess.run(cli(out, tmp_path), cwd=REPO, capture_output=True,
                                text=True, timeout=300)
        assert second.returncode == 2
        assert f"being written by process {first.pid}" in second.stderr
        assert "Traceback" not in second.stderr
    finally:
        os.kill(first.pid, signal.SIGKILL)  # a crash: its lock goes with it
        first.wait()
    assert lock_path(out).exists()  # the crashed run's file is left, but not its lock
    summary = generate(config(tmp_path, "d.h5", "executor=serial"))
    assert summary.skipped >= 1
    assert_same_records(read(out), reference["records"])
    assert not lock_path(out).exists()


def test_the_lock_is_the_process_s_own_and_is_taken_over_after_a_crash(tmp_path):
    out = tmp_path / "d.h5"
    lock_path(out).write_text('{"pid": 1, "host": "gone", "started": "-", "command": "-"}')
    with OutputLock(out):  # a file left by a crashed run holds no lock
        pid = os.fork()
        if pid == 0:  # a forked child (a local worker) does not inherit it
            try:
                with OutputLock(out):
                    os._exit(3)
            except OutputLocked:
                os._exit(0)
            os._exit(4)
        _, status = os.waitpid(pid, 0)
        assert os.waitstatus_to_exitcode(status) == 0  # refused: we hold it
    assert not lock_path(out).exists()


class FillingDisk:
    """``open`` for :mod:`datasets.store`: room for ``records`` part files, then the next
    write stops halfway with ENOSPC, as a full file system's does."""

    def __init__(self, records):
        self.records = records

    def __call__(self, path, mode="r", *args, **kwargs):
        fh = open(path, mode, *args, **kwargs)
        if "w" not in mode or ".npz." not in str(path):
            return fh
        if self.records:
            self.records -= 1
            return fh
        return _FullFile(fh)


class _FullFile:
    def __init__(self, fh):
        self.fh = fh

    def write(self, data):
        self.fh.write(data[:len(data) // 2])
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    def __getattr__(self, name):
        return getattr(self.fh, name)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.fh.close()
        return False


def test_a_disk_full_during_the_records_keeps_them_and_the_rerun_completes(
        reference, tmp_path, monkeypatch):
    monkeypatch.setattr(datasets.store, "open", FillingDisk(records=3), raising=False)
    with pytest.raises(StoreError, match=r"refused to write more .*No space left.*the 3 "
                                         r"finished records are kept.*rerun the same"):
        generate(config(tmp_path, "d.h5", "executor=serial", "executor.batch=1"))
    out = tmp_path / "d.h5"
    assert not out.exists()
    assert len(list((tmp_path / "d.h5.parts").glob("*.npz"))) == 3
    assert leftovers(tmp_path) == []  # the half-written part went with the error
    assert not lock_path(out).exists()
    monkeypatch.undo()  # space is back
    summary = generate(config(tmp_path, "d.h5", "executor=serial", "executor.batch=1"))
    assert (summary.written, summary.skipped) == (2, 3)
    assert_same_records(read(out), reference["records"])


def _file_size_limit(limit):
    def limit_files():  # in the child only: no file of this process may grow past it
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return limit_files


def test_a_disk_full_during_the_assembly_leaves_no_file_and_the_rerun_completes(
        reference, tmp_path):
    out = tmp_path / "d.h5"
    limit = reference["bytes"] // 2  # room for every record's part file, not the whole file
    full = subprocess.run(cli(out, tmp_path), cwd=REPO, capture_output=True, text=True,
                          timeout=300, preexec_fn=_file_size_limit(limit))
    parts = sorted((tmp_path / "d.h5.parts").glob("*.npz"))
    assert max(p.stat().st_size for p in parts) < limit
    assert full.returncode == 2, full.stderr
    assert "refused to write more" in full.stderr and "the 5 finished records" in full.stderr
    assert "Traceback" not in full.stderr
    assert not out.exists() and leftovers(tmp_path) == [] and len(parts) == 5
    again = subprocess.run(cli(out, tmp_path), cwd=REPO, capture_output=True, text=True,
                           timeout=300)
    assert again.returncode == 0, again.stderr
    assert "0 written (5 already done)" in again.stdout
    assert_same_records(read(out), reference["records"])


@pytest.mark.slow  # ~20 s: a Dask cluster, one of its workers killed
def test_a_dask_worker_killed_mid_run_loses_nothing(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    overrides = ("dataset.n_records=8", "executor.batch=1")
    expected = read(generate(config(tmp_path, "serial.h5", "executor=serial",
                                    *overrides)).output)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        victim = next(iter(client.run(os.getpid).values()))
        parts = tmp_path / "dask.h5.parts"
        killed = threading.Event()

        def kill_when_started():
            deadline = time.time() + 300
            while time.time() < deadline and not list(parts.glob("*.npz")):
                time.sleep(0.02)
            os.kill(victim, signal.SIGKILL)  # mid-run: records done, others running
            killed.set()

        killer = threading.Thread(target=kill_when_started, daemon=True)
        killer.start()
        summary = generate(config(tmp_path, "dask.h5", "executor=dask", *overrides,
                                  f"executor.address={cluster.scheduler_address}",
                                  "executor.workers=2"))
        killer.join()
        alive = set(client.run(os.getpid).values())
    assert killed.is_set() and victim not in alive
    assert summary.written == 8 and not summary.failures
    result = read(summary.output)
    assert_same_records(result, expected)
    np.testing.assert_array_equal(result["index"], np.arange(8))
