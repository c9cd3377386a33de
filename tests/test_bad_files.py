"""Truncated, corrupt and foreign files handed to every reader (issue 30).

Each reader of a dataset file (datasets.file_check itself, IASDataset, ``train.run``,
``benchmarks/diagnosis.py``, ``python -m models.diagnose``, ``datasets.store.load_arrays``,
``dataset.reuse`` and the experiments that read a data file) must refuse each bad file
before any work, with the error type it documents (exit code 2 and one line on stderr
for a command) and a message that names the file and what is wrong.
``python -m models.diagnose`` is also handed recordings of the other formats (.mat,
.npz, .npy, .csv) that are empty, hold the wrong variable, text in a number column or
NaN samples.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
import scipy.io

import sim
from datasets import file_check
from datasets.file_check import DatasetFileError, check_dataset_file
from datasets.store import StoreError
from tests.conftest import CONFIG_DIR, ROOT, load_benchmark, load_experiment
from tests.datasets.conftest import write_synthetic_dataset

N_RECORDS, N_SAMPLES = 6, 256
INDEX_OFFSET = 10
"""``records/index`` of row r is r + INDEX_OFFSET, so a message naming both can be told
from one naming the row twice."""


def _replace(f: h5py.File, name: str, data, **kwargs) -> None:
    del f[name]
    f.create_dataset(name, data=data, **kwargs)


def edited(change):
    """A maker of a bad file: a copy of the good one, changed by ``change(f)``."""
    def make(good: Path, bad: Path) -> None:
        shutil.copy(good, bad)
        with h5py.File(bad, "r+") as f:
            change(f)
    return make


def signal_set(row: int, sample: int, value, name: str = "signals"):
    return edited(lambda f: f[name].__setitem__((row, sample), value))


def corrupt_chunk(good: Path, bad: Path) -> None:
    """Signals that LZF compresses, with the bytes of row 2's chunk overwritten."""
    edited(lambda f: _replace(f, "signals", np.zeros((N_RECORDS, N_SAMPLES), np.float32),
                              chunks=(1, N_SAMPLES), compression="lzf"))(good, bad)
    with h5py.File(bad, "r") as f:
        chunk = f["signals"].id.get_chunk_info(2)
    with open(bad, "r+b") as fh:
        fh.seek(chunk.byte_offset)
        fh.write(b"\xff" * chunk.size)


def truncated(good: Path, bad: Path) -> None:
    bad.write_bytes(good.read_bytes()[: good.stat().st_size // 2])


# name -> (a maker (good, bad) of the bad file, what the message must say)
CASES = {
    "missing": (lambda good, bad: None, "does not exist|no such file"),
    "empty": (lambda good, bad: bad.write_bytes(b""), r"empty file \(0 bytes\)"),
    "not_hdf5": (lambda good, bad: bad.write_text("time,signal\n0,1\n"),
                 "no HDF5 signature"),
    "truncated": (truncated, r"truncated, \d+ of its \d+ bytes"),
    "corrupt_chunk": (corrupt_chunk, r"signals.?(row )?\[?2\]?.* cannot be read"),
    "no_kinds": (edited(lambda f: f.__delitem__("labels/kinds")), "lacks labels/kinds"),
    "no_fs": (edited(lambda f: f.attrs.__delitem__("fs")), "lacks the root attribute.* fs"),
    "signals_1d": (edited(lambda f: _replace(f, "signals", np.zeros(N_SAMPLES, np.float32))),
                   r"signals has shape \(256,\): accepted 2-D"),
    "signals_int": (edited(lambda f: _replace(
        f, "signals", np.zeros((N_RECORDS, N_SAMPLES), np.int32))),
        "signals has dtype int32: accepted floating point"),
    "kinds_5": (edited(lambda f: _replace(f, "labels/kinds",
                                          np.zeros((N_RECORDS, 5), np.uint8))),
                r"labels/kinds has shape \(6, 5\): accepted \(6, 6\)"),
    "short_column": (edited(lambda f: _replace(f, "records/nominal_speed",
                                               np.ones(N_RECORDS - 1))),
                     r"records/nominal_speed has shape \(5,\): accepted \(6,\)"),
    "text_labels": (edited(lambda f: _replace(f, "labels/class_id", ["0"] * N_RECORDS,
                                              dtype=h5py.string_dtype())),
                    "labels/class_id has dtype object: accepted numbers"),
    "kind_order": (edited(lambda f: f.attrs.__setitem__(
        "fault_kinds", json.dumps(list(sim.FAULT_KINDS)[::-1]))), "fault_kinds = "),
    "schema_0.9": (edited(lambda f: f.attrs.__setitem__("schema_version", "0.9")),
                   "has schema_version '0.9', expected '2.1'"),
    "foreign_hdf5": (edited(lambda f: f.attrs.__delitem__("schema_version")),
                     "no root attribute schema_version"),
    "nan": (signal_set(3, 17, np.nan), r"signals.?(row )?\[?3\]?.*1 NaN"),
    "inf": (signal_set(4, 0, np.inf), r"signals.?(row )?\[?4\]?.*1 infinite"),
    "nan_reference": (signal_set(1, 5, np.nan, "references"),
                      r"references row 1 \(records/index 11\) holds 1 NaN"),
}
ROW = {"nan": 3, "inf": 4, "corrupt_chunk": 2}
"""The bad record of a case, the one ``models.diagnose --row`` is pointed at."""


@pytest.fixture(scope="module")
def good(tmp_path_factory) -> Path:
    """A 6-record schema-2 file by datasets.store's own writer, with references, a real
    case (load_arrays builds a sim.Case of it) and records/index = row + 10."""
    path = write_synthetic_dataset(tmp_path_factory.mktemp("good") / "good.h5",
                                   [0, 1, 2, 9, 18, 0], 900.0, 60.0, n_samples=N_SAMPLES)
    case = json.dumps(sim.Case().to_dict(), sort_keys=True)
    with h5py.File(path, "r+") as f:
        _replace(f, "records/case", [case] * N_RECORDS, dtype=h5py.string_dtype())
        f["records/index"][:] = np.arange(N_RECORDS) + INDEX_OFFSET
        f.create_dataset("references", data=f["signals"][:], chunks=(1, N_SAMPLES),
                         compression="lzf")
    return path


@pytest.fixture(scope="module")
def bad(good, tmp_path_factory) -> dict[str, Path]:
    """Every bad file of CASES, made once: name -> path."""
    root = tmp_path_factory.mktemp("bad")
    out = {name: root / f"{name}.h5" for name in CASES}
    for name, (make, _) in CASES.items():
        make(good, out[name])
    return out


def assert_names(message: str, path: Path, case: str) -> None:
    assert str(path) in message, message
    assert re.search(CASES[case][1], message), message


def assert_one_line(err: str, path: Path, case: str) -> None:
    assert "Traceback" not in err and err.count("\n") == 1, err
    assert_names(err, path, case)


def no_work(*args, **kwargs):
    pytest.fail("the work started before the file was refused")


# --- the good file and the checker --------------------------------------------------------

def test_good_files_pass_a_schema1_file_too(good, tmp_path):
    from datasets.splits import read_table
    from datasets.store import load_arrays
    from datasets.torch_dataset import IASDataset

    assert check_dataset_file(good, references=True) == "2.1"
    assert len(IASDataset(good)) == N_RECORDS
    assert load_arrays(good, references=True)["references"].shape == (N_RECORDS, N_SAMPLES)
    old = tmp_path / "old.h5"
    shutil.copy(good, old)
    with h5py.File(old, "r+") as f:  # the layout schema 1.1 wrote
        for name in ("labels/interaction", "labels/contributions_coherence", "records/unit",
                     "records/effects_seed", "records/reference_seed", "records/encoder_seed",
                     "records/reference_encoder_seed", "references"):
            del f[name]
        f.attrs["schema_version"] = "1.1"
        del f.attrs["unit_family"]
    assert check_dataset_file(old) == "1.1"
    assert read_table(old).schema_version == "1.1"
    with pytest.raises(DatasetFileError, match="holds no references"):
        check_dataset_file(old, references=True)


@pytest.mark.parametrize("case", list(CASES))
def test_the_checker_names_the_file_and_what_is_wrong(bad, case):
    kind = FileNotFoundError if case == "missing" else DatasetFileError
    with pytest.raises(kind) as err:
        check_dataset_file(bad[case])
    assert_names(str(err.value), bad[case], case)
    assert str(err.value).startswith(str(bad[case]))


def test_the_scan_goes_by_blocks_and_names_the_first_bad_record(good, tmp_path,
                                                                 monkeypatch):
    path = tmp_path / "late.h5"
    shutil.copy(good, path)
    with h5py.File(path, "r+") as f:
        f["signals"][5, 3] = np.nan
        f["signals"][4, 0] = -np.inf
    monkeypatch.setattr(file_check, "SCAN_BYTES", 2 * N_SAMPLES * 4)  # two rows a block
    with pytest.raises(DatasetFileError, match=r"signals row 4 \(records/index 14\) holds 1 "
                                               "infinite samples of 256"):
        check_dataset_file(path)
    assert check_dataset_file(path, scan_samples=False) == "2.1"


# --- the readers --------------------------------------------------------------------------

@pytest.mark.parametrize("case", list(CASES))
def test_the_torch_dataset_refuses(bad, case):
    from datasets.torch_dataset import IASDataset

    with pytest.raises(FileNotFoundError if case == "missing" else ValueError) as err:
        IASDataset(bad[case])
    assert_names(str(err.value), bad[case], case)


@pytest.mark.parametrize("case", list(CASES))
def test_train_exits_2_with_one_line(bad, case, tmp_path, capsys):
    from hydra import compose, initialize_config_dir

    import train

    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
        cfg = compose(config_name="train", overrides=[
            f"data.paths=[{bad[case]}]", "trainer.progress=false", "trainer.device=cpu"])
    assert train.run(cfg, tmp_path / "run") == train.EXIT_CONFIG
    assert_one_line(capsys.readouterr().err, bad[case], case)


@pytest.fixture(scope="module")
def benchmark():
    return load_benchmark("diagnosis")


@pytest.mark.parametrize("case", list(CASES))
def test_the_benchmark_exits_2_with_one_line(bad, case, benchmark, tmp_path, monkeypatch,
                                             capsys):
    monkeypatch.setattr(benchmark, "load_arrays", no_work)
    monkeypatch.setattr(benchmark, "split_records", no_work)
    assert benchmark.main(["--data", str(bad[case]), "--out", str(tmp_path)]) == 2
    assert_one_line(capsys.readouterr().err, bad[case], case)


@pytest.mark.parametrize("case", [c for c in CASES if c != "missing"])
def test_the_misses_tool_exits_2_before_loading_the_network(bad, case, tmp_path, capsys):
    checkpoint = tmp_path / "best.pt"
    checkpoint.write_bytes(b"not read: the data are refused first")
    with pytest.raises(SystemExit) as exit_:
        load_benchmark("misses").main(["--data", str(bad[case]), "--checkpoint",
                                       str(checkpoint)])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert_names(err.replace("\n", " "), bad[case], case)  # argparse's usage, then the line


# experiments/ that read a data file -> their other arguments ({tmp}: the test's folder)
EXPERIMENTS = {
    "fault_power": [],
    "fault_response_power": [],
    "kind_subset": ["--run", "{tmp}", "--kind", "localized_inner", "--out", "{tmp}/sub.h5"],
    "without_same_part": ["--out", "{tmp}/without.h5"],
    "resolution_probe": [],
    "level_probe": [],
    "phase_probe": [],
    "phase_probe --checkpoint": ["--checkpoint", "{tmp}/best.pt"],
}


@pytest.fixture(scope="module")
def experiments():
    return {name: load_experiment(name.split()[0]) for name in EXPERIMENTS}


@pytest.mark.parametrize("name", list(EXPERIMENTS))
@pytest.mark.parametrize("case", list(CASES))
def test_the_experiments_exit_2_with_one_line(bad, case, name, experiments, tmp_path,
                                              capsys):
    (tmp_path / "best.pt").write_bytes(b"not read: the data are refused first")
    argv = ["--data", str(bad[case]),
            *(a.format(tmp=tmp_path) for a in EXPERIMENTS[name])]
    with pytest.raises(SystemExit) as exit_:
        experiments[name].main(argv)
    assert exit_.value.code == 2
    assert_one_line(capsys.readouterr().err, bad[case], case)


# A file without schema_version is plain HDF5 to models.diagnose (its datasets read as
# variables), and it reads no references.
DIAGNOSE_CASES = [c for c in CASES if c not in ("foreign_hdf5", "nan_reference")]


@pytest.mark.parametrize("case", DIAGNOSE_CASES)
def test_models_diagnose_exits_2_with_one_line_on_a_dataset_file(bad, case, monkeypatch,
                                                                 capsys):
    from models.recordings import diagnose

    monkeypatch.setattr(diagnose, "analyse", no_work)
    argv = [str(bad[case]), "--row", str(ROW.get(case, 0)), "--bearing", "planet_6305",
            "--no-figure"]
    assert diagnose.main(argv) == 2
    assert_one_line(capsys.readouterr().err, bad[case], case)


def _recording(path: Path, kind: str) -> None:
    """Write a bad recording of another format than HDF5 (see RECORDINGS)."""
    x = np.sin(0.1 * np.arange(2000))
    gap = x.copy()
    gap[5] = np.nan
    rows = [f"{k / 1000},{v}" for k, v in enumerate(x)]
    if kind == "empty":
        path.write_bytes(b"")
    elif kind == "truncated":
        np.savez(path.with_suffix(".tmp.npz"), signal=x, fs=1000.0)
        path.write_bytes(path.with_suffix(".tmp.npz").read_bytes()[:300])
    elif kind == "wrong_variable" and path.suffix == ".mat":
        scipy.io.savemat(path, {"other": x, "fs": 1000.0})
    elif kind == "wrong_variable":
        np.savez(path, other=x, fs=1000.0)
    elif kind == "nan" and path.suffix == ".mat":
        scipy.io.savemat(path, {"signal": gap, "fs": 1000.0})
    elif kind == "nan" and path.suffix == ".npy":
        np.save(path, gap)
    elif kind == "nan":
        np.savez(path, signal=gap, fs=1000.0)
    elif kind == "text":
        rows[9] = "0.009,abc"
        path.write_text("\n".join(["time,signal", *rows]) + "\n")
    elif kind == "csv_nan":
        rows[9] = "0.009,nan"
        path.write_text("\n".join(["time,signal", *rows]) + "\n")


RECORDINGS = [
    ("empty.mat", "empty", None, r"empty file \(0 bytes\)"),
    ("empty.npz", "empty", None, r"empty file \(0 bytes\)"),
    ("empty.npy", "empty", None, r"empty file \(0 bytes\)"),
    ("empty.csv", "empty", None, r"empty file \(0 bytes\)"),
    ("truncated.npz", "truncated", None, "cannot be read as a .npz file"),
    ("wrong.mat", "wrong_variable", "signal", "no variable 'signal' in the file: it holds "
                                              "fs, other"),
    ("wrong.npz", "wrong_variable", "signal", "no variable 'signal'"),
    ("gap.mat", "nan", None, r"signal holds 1 NaN samples of 2000 \(the first at sample 5\)"),
    ("gap.npy", "nan", None, "array holds 1 NaN samples"),
    ("gap.npz", "nan", None, "signal holds 1 NaN samples"),
    ("gap.csv", "csv_nan", None, "signal holds 1 NaN samples"),
    ("text.csv", "text", None, "line 11, column 'signal' holds 'abc', not a number"),
]


@pytest.mark.parametrize("name, kind, variable, match", RECORDINGS)
def test_models_diagnose_exits_2_with_one_line_on_a_bad_recording(name, kind, variable,
                                                                  match, tmp_path,
                                                                  monkeypatch, capsys):
    from models.recordings import diagnose

    path = tmp_path / name
    _recording(path, kind)
    monkeypatch.setattr(diagnose, "analyse", no_work)
    argv = [str(path), "--bearing", "cwru_6205_de", "--shaft-hz", "30", "--no-figure",
            *(["--variable", variable] if variable else [])]
    assert diagnose.main(argv) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.count("\n") == 1, err
    assert str(path) in err and re.search(match, err), err


@pytest.mark.parametrize("command", [
    ["-m", "models.diagnose", "{path}", "--row", "0", "--no-figure"],
    ["benchmarks/diagnosis.py", "--data", "{path}", "--out", "{out}"],
])
def test_the_commands_print_no_traceback(bad, command, tmp_path):
    path = bad["truncated"]
    argv = [a.format(path=path, out=tmp_path) for a in command]
    run = subprocess.run([sys.executable, *argv], cwd=ROOT, capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == 2, run.stderr
    assert_one_line(run.stderr, path, "truncated")


# --- the readers datasets.store and datasets.generate call the checker in -----------------

@pytest.mark.parametrize("case", list(CASES))
def test_load_arrays_refuses(bad, case):
    from datasets.store import load_arrays

    with pytest.raises((StoreError, FileNotFoundError) if case == "missing"
                       else StoreError) as err:
        load_arrays(bad[case])
    assert_names(str(err.value), bad[case], case)


@pytest.mark.parametrize("case", list(CASES))
def test_dataset_reuse_refuses_before_any_work(bad, case, tmp_path, monkeypatch):
    from hydra import compose, initialize_config_dir

    from datasets import executors
    from datasets.generate import generate
    from datasets.schema import load_config

    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
        cfg = compose(config_name="generate", overrides=[
            "dataset=small", "dataset.n_records=2", "executor=serial",
            "executor.progress=false", f"dataset.output={tmp_path / 'new.h5'}",
            f"dataset.reuse=[{bad[case]}]"])
    monkeypatch.setattr(executors, "run", no_work)
    with pytest.raises(StoreError) as err:
        generate(load_config(cfg))
    assert_names(str(err.value), bad[case], case)
    assert not (tmp_path / "new.h5").exists() and not (tmp_path / "new.h5.parts").exists()
