"""The generator: determinism across executors, crash safety, resume, failures, labels."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
from hydra import compose, initialize_config_dir

import sim
from datasets.generate import generate
from datasets.labels import class_id
from datasets.schema import load_config
from datasets.store import StoreError

REPO = Path(__file__).resolve().parents[2]
CONFIG_DIR = REPO / "configs"
# Short records keep these tests quick; 3 levels per range make conditions repeat.
TINY = ["dataset=small", "dataset.n_records=5", "signal.duration=0.3",
        "signal.settle_time=0.2", "dataset.coherence_nperseg=256", "operating.levels=2",
        "executor.progress=false"]


def config(tmp, name="d.h5", *overrides):
    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
        cfg = compose(config_name="generate",
                      overrides=[*TINY, f"dataset.output={tmp / name}", *overrides])
    return load_config(cfg)


def read(path):
    with h5py.File(path, "r") as f:
        return {"signals": f["signals"][:], "kinds": f["labels/kinds"][:],
                "contributions": f["labels/contributions"][:],
                "class_id": f["labels/class_id"][:], "case": list(f["records/case"][:]),
                "index": f["records/index"][:], "seed": f["records/seed"][:],
                "rpm": f["operating/input_speed_rpm"][:]}


def assert_same_records(a, b):
    for key in ("signals", "kinds", "contributions", "class_id", "index", "seed", "rpm"):
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    assert a["case"] == b["case"]


@pytest.fixture(scope="module")
def serial_reference(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("serial")
    summary = generate(config(tmp, "d.h5", "executor=serial"))
    assert summary.written == 5 and not summary.failures
    return read(summary.output)


def test_local_pool_gives_the_serial_records(serial_reference, tmp_path):
    summary = generate(config(tmp_path, "d.h5", "executor=local", "executor.workers=2"))
    assert_same_records(read(summary.output), serial_reference)


@pytest.mark.slow  # ~35 s: a local Dask cluster (test_schema2's Dask test stays in the default)
def test_dask_local_cluster_gives_the_serial_records(serial_reference, tmp_path):
    pytest.importorskip("dask.distributed")
    summary = generate(config(tmp_path, "d.h5", "executor=dask_local", "executor.workers=2"))
    assert_same_records(read(summary.output), serial_reference)


def test_labels_match_each_records_parameters(serial_reference):
    ref = serial_reference
    for row, case_json in enumerate(ref["case"]):
        case = sim.Case.from_dict(json.loads(case_json))
        kinds = [f.kind for f in case.faults]
        hot = np.array([k in kinds for k in sim.FAULT_KINDS], np.uint8)
        np.testing.assert_array_equal(ref["kinds"][row], hot)
        assert ref["class_id"][row] == class_id(kinds)
        assert ref["rpm"][row] == case.operating.input_speed_rpm
        for fault in case.faults:  # balls draw even waviness orders (odd ones do nothing)
            if fault.kind == "distributed_ball":
                assert fault.order % 2 == 0
        contributions = ref["contributions"][row]
        assert np.all((contributions >= 0) & (contributions <= 1))
        assert np.all(contributions[hot == 0] == 0)
        if kinds:
            assert contributions.sum() == pytest.approx(1.0, abs=1e-5)


def test_rerun_skips_what_is_done_and_another_config_refuses(serial_reference, tmp_path):
    first = generate(config(tmp_path, "d.h5", "executor=serial"))
    again = generate(config(tmp_path, "d.h5", "executor=serial"))
    assert again.written == 0 and again.skipped == 5
    assert not (tmp_path / "d.h5.parts").exists()  # a rerun leaves no empty work directory
    with pytest.raises(StoreError, match="another config"):
        generate(config(tmp_path, "d.h5", "executor=serial", "dataset.seed=1"))
    assert_same_records(read(first.output), serial_reference)  # untouched
    replaced = generate(config(tmp_path, "d.h5", "executor=serial", "dataset.seed=1",
                               "dataset.overwrite=true"))
    assert replaced.written == 5


def test_a_larger_dataset_copies_the_records_a_smaller_one_holds(serial_reference, tmp_path):
    """Record i is a pure function of (seed, i), so a 7-record dataset that reuses the
    5-record one simulates only records 5 and 6, and equals one made from scratch."""
    small = generate(config(tmp_path, "five.h5", "executor=serial")).output
    seven = ["executor=serial", "dataset.n_records=7"]
    grown = generate(config(tmp_path, "seven.h5", *seven, f"dataset.reuse=[{small}]"))
    assert (grown.written, grown.reused, grown.skipped) == (2, 5, 0)
    scratch = generate(config(tmp_path, "scratch.h5", *seven))
    assert_same_records(read(grown.output), read(scratch.output))
    first_five = {k: v[:5] for k, v in read(grown.output).items()}
    assert_same_records(first_five, serial_reference)

    other = generate(config(tmp_path, "other.h5", "executor=serial", "dataset.seed=1")).output
    for reuse, message in ((other, "holds other records"),
                           (tmp_path / "missing.h5", "is not a finished dataset file")):
        with pytest.raises(StoreError, match=f"dataset.reuse: .* {message}"):
            generate(config(tmp_path, "refused.h5", *seven, f"dataset.reuse=[{reuse}]"))
        assert not (tmp_path / "refused.h5").exists()  # refused before any work
        assert not (tmp_path / "refused.h5.parts").exists()


def test_sigkill_mid_run_leaves_no_partial_file_and_resume_matches(serial_reference,
                                                                   tmp_path):
    out = tmp_path / "d.h5"
    args = [sys.executable, "-m", "datasets.generate", *TINY, "executor=serial", "executor.batch=1",
            f"dataset.output={out}", f"hydra.run.dir={tmp_path / 'run'}"]
    proc = subprocess.Popen(args, cwd=REPO, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    parts = tmp_path / "d.h5.parts"
    deadline = time.time() + 120
    while time.time() < deadline and len(list(parts.glob("*.npz"))) < 2:
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not out.exists()  # readers never see a partial file
    done = sorted(parts.glob("*.npz"))
    assert 2 <= len(done) < 5
    for part in done:  # and every record left behind is whole
        with np.load(part) as z:
            assert z["signal"].shape == serial_reference["signals"].shape[1:]
    resumed = subprocess.run(args, cwd=REPO, capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    assert f"{5 - len(done)} written ({len(done)} already done)" in resumed.stdout
    assert_same_records(read(out), serial_reference)
    assert not parts.exists()


def test_a_failing_record_is_retried_then_reported_not_stored(tmp_path, monkeypatch):
    import sim.batch

    real = sim.batch.simulate_batch
    calls = []

    def flaky(cases, **kwargs):
        results = real(cases, **kwargs)
        for k, case in enumerate(cases):
            if case.name == "record3":
                calls.append(case.name)
                results[k] = sim.SimulationError(f"case {case.name!r}: injected failure")
        return results

    monkeypatch.setattr(sim.batch, "simulate_batch", flaky)
    summary = generate(config(tmp_path, "d.h5", "executor=serial", "dataset.max_retries=2"))
    assert list(summary.failures) == [3] and "injected failure" in summary.failures[3]
    assert len(calls) == 3  # the first try and two retries
    with h5py.File(summary.output, "r") as f:
        assert 3 not in f["records/index"][:]
        assert list(f["failed/index"][:]) == [3]
        assert f["signals"].shape[0] == 4
    # Once the cause is gone, rerunning the same command gives it another chance.
    monkeypatch.setattr(sim.batch, "simulate_batch", real)
    again = generate(config(tmp_path, "d.h5", "executor=serial", "dataset.max_retries=2"))
    assert again.written == 1 and not again.failures
    with h5py.File(again.output, "r") as f:
        assert list(f["records/index"][:]) == [0, 1, 2, 3, 4]


def test_a_dying_worker_is_retried_then_reported(tmp_path, monkeypatch):
    import sim.batch

    real = sim.batch.simulate_batch

    def fatal(cases, **kwargs):
        if any(case.name.startswith("record1") for case in cases):
            os._exit(17)  # the worker process dies mid-record
        return real(cases, **kwargs)

    monkeypatch.setattr(sim.batch, "simulate_batch", fatal)  # forked workers inherit it
    summary = generate(config(tmp_path, "d.h5", "executor=local", "executor.workers=2",
                              "dataset.max_retries=1"))
    assert list(summary.failures) == [1] and "worker died" in summary.failures[1]
    with h5py.File(summary.output, "r") as f:
        assert sorted(f["records/index"][:]) == [0, 2, 3, 4]


def test_a_run_that_cannot_start_fails_only_the_records_that_need_it(tmp_path, monkeypatch):
    """One case of a batched call refused before integration (as the IMEX step's check
    raises on a static start with a negative stiffness eigenvalue) used to fail every
    record of the call; each run is then simulated alone, bit for bit as batched."""
    import sim
    import sim.batch

    reference = read(generate(config(tmp_path, "ref.h5", "executor=serial")).output)
    real_batch, real_simulate = sim.batch.simulate_batch, sim.simulate

    def refused(case):
        if case.name == "record3":
            raise ValueError("stiffness has a negative eigenvalue (injected)")

    def batch(cases, **kwargs):
        for case in cases:
            refused(case)
        return real_batch(cases, **kwargs)

    def alone(case, *args, **kwargs):
        refused(case)
        return real_simulate(case, *args, **kwargs)

    monkeypatch.setattr(sim.batch, "simulate_batch", batch)
    monkeypatch.setattr(sim, "simulate", alone)
    summary = generate(config(tmp_path, "d.h5", "executor=serial", "dataset.max_retries=0"))
    assert list(summary.failures) == [3] and "negative eigenvalue" in summary.failures[3]
    got = read(summary.output)
    with h5py.File(summary.output, "r") as f:
        assert list(f["records/index"][:]) == [0, 1, 2, 4]
    kept = [0, 1, 2, 4]
    np.testing.assert_array_equal(got["signals"], reference["signals"][kept])
