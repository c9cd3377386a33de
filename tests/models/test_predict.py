"""python -m models.predict: a recording diagnosed by a rig classifier or an IAS CNN
checkpoint, the same per-window answers as the classifier's own calls, and bad input
refused before any work (exit 2, one line naming it)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
from threadpoolctl import threadpool_limits

import train
from datasets.labels import class_id, class_name
from datasets.store import load_arrays
from models.base import Records
from models.learned.checkpoint import load_checkpoint, save_checkpoint
from models.recordings import predict
from models.rig.classifier import CLASSES, RigClassifier
from sim import FAULT_KINDS
from tests.test_train import compose_train, schema2_dataset  # noqa: F401 - a fixture

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "tests" / "data"
RIG = REPO / "docs" / "real_data" / "rig_classifier" / "rig_classifier.npz"


def run(capsys, *argv) -> tuple[int, str, str]:
    code = predict.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def refused(capsys, *argv) -> str:
    code, out, err = run(capsys, *argv)
    assert code == 2 and not out, (code, out)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("predict: error: "), err
    return lines[0]


# -- the rig classifier ----------------------------------------------------------------------

@pytest.mark.parametrize("name, bearing, expected", [("cwru_130_de", "cwru_6205_de", "outer"),
                                                     ("mfpt_inner", "mfpt", "inner")])
def test_the_rig_classifier_gives_its_own_window_classes(capsys, name, bearing, expected):
    path = DATA / f"{name}.npz"
    code, out, _ = run(capsys, path, "--checkpoint", RIG, "--bearing", bearing, "--json")
    assert code == 0
    report = json.loads(out)
    with np.load(path) as f:  # independently: the classifier on the file's own numbers
        x, fs = f["signal"], float(f["fs"])
        shaft_hz = float(f["shaft_hz"]) if "shaft_hz" in f.files else float(f["rpm"]) / 60
    with threadpool_limits(1, "openmp"):
        labels = list(RigClassifier.load(RIG).predict(x, fs, shaft_hz, bearing))
    assert report["checkpoint"]["kind"] == "rig_classifier"
    assert report["windows"]["count"] == len(labels) >= 2
    assert report["per_window"]["class"] == labels
    assert report["shares"] == {c: labels.count(c) / len(labels) for c in CLASSES}
    majority = max(CLASSES, key=labels.count)
    assert report["verdict"] == {"class": majority, "share": labels.count(majority) / len(labels)}
    assert majority == expected  # the committed checkpoint on these excerpts


def test_the_command_prints_the_rig_table():
    out = subprocess.run([sys.executable, "-m", "models.predict",
                          str(DATA / "cwru_130_de.npz"), "--checkpoint", str(RIG),
                          "--bearing", "cwru_6205_de"], capture_output=True, text=True,
                         cwd=REPO, check=True, env={**os.environ, "OMP_NUM_THREADS": "1"}
                         ).stdout
    assert "windows     5 of 12000 samples (1 s)" in out
    assert "outer        1.00" in out and "verdict: outer (100% of the windows)" in out


def test_the_rig_classifier_refuses_what_it_was_not_trained_for(capsys, tmp_path):
    cwru = DATA / "cwru_130_de.npz"
    for extra, message in (
            (("--input-rpm", "600"), "--input-rpm: not read by this checkpoint, a rig classifier"),
            (("--variable", "nosuch"), "no variable 'nosuch' in the file: it holds"),
            (("--fs", "6000"), "fs = 6000 Hz (--fs or the file's): accepted 12000-48828 Hz"),
            (("--fs", "60000"), "fs = 60000 Hz (--fs or the file's): accepted 12000-48828 Hz")):
        line = refused(capsys, cwru, "--checkpoint", RIG, "--bearing", "cwru_6205_de", *extra)
        assert message in line
    line = refused(capsys, cwru, "--checkpoint", tmp_path / "none.npz",
                   "--bearing", "cwru_6205_de")
    assert "--checkpoint" in line and "none.npz: no such file" in line
    line = refused(capsys, cwru, "--checkpoint", RIG, "--balls", "8", "--ball-d", "0.007",
                   "--pitch-d", "0.04")
    assert ("bearing custom (8 balls, d = 7 mm, D = 40 mm, contact 0 deg): accepted the "
            "geometry of a bearing this rig classifier was trained for: cwru_6205_de, mfpt"
            ) in line
    line = refused(capsys, cwru, "--checkpoint", RIG, "--bearing", "planet_6305")
    assert "bearing planet_6305: its outer race turns; accepted a bearing whose inner" in line
    ias = tmp_path / "ias.npz"
    np.savez(ias, signal=60 + np.sin(np.arange(24000)), fs=12000.0, rpm=1796.0,
             quantity="ias")
    line = refused(capsys, ias, "--checkpoint", RIG, "--bearing", "cwru_6205_de")
    assert "signal is an IAS: accepted an accelerometer channel" in line

    # A classifier of a band: a sampling rate below twice its top is refused.
    rng = np.random.default_rng(0)
    banded = RigClassifier(model="logistic", window=0.5, band=(1000.0, 5500.0))
    n = len(feature_count_names(banded))
    banded.fit_features(rng.standard_normal((40, n)), np.arange(40) % 4,
                        bearings={"cwru_6205_de": None}, fs_range=(10000.0, 12000.0),
                        shaft_hz_range=(28.0, 30.0))
    path = banded.save(tmp_path / "banded.npz")
    line = refused(capsys, cwru, "--checkpoint", path, "--bearing", "cwru_6205_de",
                   "--fs", "10000")
    assert ("fs = 10000 Hz (--fs or the file's) is too low for the rig classifier's band "
            "1000-5500 Hz: accepted fs > 11000 Hz") in line
    assert run(capsys, cwru, "--checkpoint", path, "--bearing", "cwru_6205_de")[0] == 0


def feature_count_names(clf: RigClassifier) -> list[str]:
    from models.rig.classifier import feature_names

    return feature_names(clf.harmonics)


# -- the IAS CNN -----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def cnn_runs(schema2_dataset, tmp_path_factory, torch_one_thread):  # noqa: F811
    """Three tiny networks of one epoch: plain; read against each record's stored
    healthy reference with its load torque; and that on the IAS as each unit's encoder
    measures it (what the benchmark's network reads, data.measured=true)."""
    common = ("data.split.by=unit", "model=wdcnn_small", "data.length=512",
              "trainer.max_epochs=1", "trainer.patience=null")
    plain = tmp_path_factory.mktemp("plain")
    train.train(compose_train(schema2_dataset, *common), plain)
    reference = ("+data.record_spectrum={nfft:2048,bins:128}",
                 "data.healthy_reference=stored", "data.scalars=[load_torque]")
    stored = tmp_path_factory.mktemp("stored")
    train.train(compose_train(schema2_dataset, *common, *reference), stored)
    measured = tmp_path_factory.mktemp("measured")
    train.train(compose_train(schema2_dataset, *common, *reference, "data.measured=true"),
                measured)
    return {"plain": plain / "checkpoints" / "best.pt",
            "stored": stored / "checkpoints" / "best.pt",
            "measured": measured / "checkpoints" / "best.pt"}


@pytest.fixture(scope="module")
def record(schema2_dataset, tmp_path_factory):  # noqa: F811
    """Record 0 of the fixture and its stored healthy reference, as .npz files (rad/s)."""
    arrays = load_arrays(schema2_dataset, rows=[0], references=True)
    out = tmp_path_factory.mktemp("record")
    fs = float(arrays["fs"])
    np.savez(out / "record.npz", signal=arrays["signals"][0], fs=fs)
    np.savez(out / "reference.npz", signal=arrays["references"][0], fs=fs)
    return {"path": out / "record.npz", "reference": out / "reference.npz", "fs": fs,
            "signal": arrays["signals"][0], "healthy": arrays["references"][0],
            "load_torque": float(arrays["operating"][0, 1])}


def check_verdicts(report, scores, thresholds):
    present = scores > thresholds
    for i, kind in enumerate(FAULT_KINDS):
        entry = report["kinds"][kind]
        assert entry["share"] == pytest.approx(present[:, i].mean(), abs=1e-12)
        np.testing.assert_allclose(entry["mean_probability"], scores[:, i].mean(), rtol=1e-6)
        assert entry["present"] == (present[:, i].mean() >= 0.5)
    assert report["compound_type"] == class_name(class_id(
        [k for k in FAULT_KINDS if report["kinds"][k]["present"]]))


def test_the_ias_cnn_diagnoses_each_window_as_a_record(capsys, cnn_runs, record, tmp_path):
    from models.learned.cnn_diagnoser import CNNDiagnoser

    ckpt = cnn_runs["plain"]
    diag = CNNDiagnoser.from_checkpoint(ckpt, device="cpu")
    x, fs = record["signal"], record["fs"]
    # The default window: the training records' length, 0.4 s, so the record is one
    # window and its outputs are the record's own.
    code, out, _ = run(capsys, record["path"], "--checkpoint", ckpt, "--device", "cpu",
                       "--json")
    assert code == 0
    report = json.loads(out)
    assert report["checkpoint"]["kind"] == "ias_cnn"
    assert report["windows"] == {"count": 1, "samples": 2048, "duration_s": 2048 / fs}
    scores = diag.record_outputs(Records(x[None], fs))[0]
    np.testing.assert_allclose(report["per_window"]["probabilities"], scores, rtol=1e-5,
                               atol=1e-7)
    check_verdicts(report, scores, diag.thresholds_)
    # Windows of the network's input, 512 samples: the 2048-sample record gives 4; and a
    # checkpoint holding no record length (an older one) takes that window.
    quarters = diag.record_outputs(Records(x[:2048].reshape(4, 512), fs))[0]
    old = tmp_path / "old.pt"
    state = load_checkpoint(ckpt)
    state["meta"] = {k: v for k, v in state["meta"].items() if k != "record_samples"}
    save_checkpoint(old, {k: v for k, v in state.items() if k != "format"})
    for argv in (("--checkpoint", ckpt, "--record-s", "0.1"), ("--checkpoint", old)):
        code, out, _ = run(capsys, record["path"], *argv, "--device", "cpu", "--json")
        assert code == 0
        report = json.loads(out)
        assert report["windows"] == {"count": 4, "samples": 512, "duration_s": 512 / fs}
        np.testing.assert_allclose(report["per_window"]["probabilities"], quarters,
                                   rtol=1e-5, atol=1e-7)
        check_verdicts(report, quarters, diag.thresholds_)
    # The table.
    code, out, _ = run(capsys, record["path"], "--checkpoint", ckpt, "--device", "cpu")
    assert code == 0 and "compound type: " in out
    assert all(kind in out for kind in FAULT_KINDS)


def test_the_ias_cnn_refuses_other_inputs(capsys, cnn_runs, record, tmp_path):
    ckpt, path = cnn_runs["plain"], record["path"]
    line = refused(capsys, path, "--checkpoint", ckpt, "--bearing", "cwru_6205_de")
    assert "--bearing: not read by this checkpoint, a planet-bearing IAS CNN" in line
    line = refused(capsys, path, "--checkpoint", ckpt, "--shaft-rpm", "1796")
    assert "--shaft-rpm: not read by this checkpoint" in line
    line = refused(capsys, path, "--checkpoint", ckpt, "--input-rpm", "600")
    assert "--input-rpm: not read by this IAS CNN" in line
    line = refused(capsys, DATA / "cwru_130_de.npz", "--checkpoint", ckpt)
    assert "is an acceleration (vibration) recording" in line and "5120 Hz" in line
    other = tmp_path / "vibration.npz"  # not marked as such: its sampling rate is refused
    with np.load(DATA / "cwru_130_de.npz") as f:
        np.savez(other, signal=f["signal"], fs=f["fs"])
    line = refused(capsys, other, "--checkpoint", ckpt)
    assert "fs = 12000 Hz (the recording: --fs or the file's): accepted 5120 Hz" in line
    line = refused(capsys, path, "--checkpoint", ckpt, "--variable", "nosuch")
    assert "no variable 'nosuch'" in line
    line = refused(capsys, path, "--checkpoint", ckpt, "--record-s", "0.05")
    assert "--record-s 0.05" in line and "accepted >= 0.1 s" in line
    fluctuation = tmp_path / "fluctuation.npz"
    np.savez(fluctuation, signal=record["signal"] - record["signal"].mean(), fs=record["fs"])
    line = refused(capsys, fluctuation, "--checkpoint", ckpt)
    assert "accepted the carrier IAS itself, mean > 0 rad/s" in line


def test_a_stored_reference_network_needs_the_units_healthy_recording(capsys, cnn_runs,
                                                                     record):
    from models.learned.cnn_diagnoser import CNNDiagnoser

    ckpt = cnn_runs["stored"]
    # Everything missing in one line, with all the network reads.
    line = refused(capsys, record["path"], "--checkpoint", ckpt)
    assert ("--load-torque, --reference: missing: this IAS CNN reads, beside the carrier "
            "IAS [rad/s] at 5120 Hz, the load torque [N m] of the operating condition "
            "(--load-torque VALUE) and the unit's own healthy IAS recording at the same "
            "condition, a stored healthy reference (--reference FILE); a row of a dataset "
            "file (FILE --row N) gives them from the file") in line
    line = refused(capsys, record["path"], "--checkpoint", ckpt, "--input-rpm", "600",
                   "--load-torque", "20")
    assert ("--input-rpm: not read by this IAS CNN (no simulated healthy reference in its "
            "meta); --reference: missing: this IAS CNN reads") in line
    torque = record["load_torque"]
    code, out, _ = run(capsys, record["path"], "--checkpoint", ckpt, "--device", "cpu",
                       "--reference", record["reference"], "--load-torque", torque,
                       "--record-s", "0.4", "--json")
    assert code == 0
    report = json.loads(out)
    assert report["operating"] == {"input_rpm": None, "load_torque_nm": torque,
                                   "from_file": []}
    assert report["overridden"] == {}
    diag = CNNDiagnoser.from_checkpoint(ckpt, device="cpu")
    scores = diag.record_outputs(Records(record["signal"][None], record["fs"],
                                         operating=np.array([[np.nan, torque]]),
                                         references=record["healthy"][None]))[0]
    np.testing.assert_allclose(report["per_window"]["probabilities"], scores, rtol=1e-5,
                               atol=1e-7)
    check_verdicts(report, scores, diag.thresholds_)


def test_a_dataset_row_brings_its_condition_and_healthy_reference(capsys, cnn_runs,
                                                                  schema2_dataset,  # noqa: F811
                                                                  tmp_path):
    """The README's line, ``python -m models.predict FILE --row N --checkpoint CKPT``, on a
    row of a dataset file: the row's load torque and stored reference are read from the
    file, and the scores are those of the same record with the flags given."""
    ckpt, row = cnn_runs["stored"], 3
    arrays = load_arrays(schema2_dataset, rows=[row], references=True)
    fs, torque = float(arrays["fs"]), float(arrays["operating"][0, 1])
    code, out, _ = run(capsys, schema2_dataset, "--row", row, "--checkpoint", ckpt)
    assert code == 0
    assert f"operating   -, {torque:g} N m (the file's)" in out
    assert f"reference   {schema2_dataset}: references[{row}]" in out
    assert "overridden" not in out
    code, out, _ = run(capsys, schema2_dataset, "--row", row, "--checkpoint", ckpt, "--json")
    report = json.loads(out)
    assert report["operating"]["from_file"] == ["load_torque"] and report["overridden"] == {}
    # The same record and reference as files of their own, the condition as a flag.
    np.savez(tmp_path / "row.npz", signal=arrays["signals"][0], fs=fs)
    np.savez(tmp_path / "reference.npz", signal=arrays["references"][0], fs=fs)

    def explicit(load_torque):
        code, out, _ = run(capsys, tmp_path / "row.npz", "--checkpoint", ckpt, "--json",
                           "--load-torque", load_torque, "--reference",
                           tmp_path / "reference.npz")
        assert code == 0
        return json.loads(out)

    np.testing.assert_allclose(report["per_window"]["probabilities"],
                               explicit(torque)["per_window"]["probabilities"], rtol=1e-6)
    # A flag overrides the file's value, and the output says so in one line.
    code, out, _ = run(capsys, schema2_dataset, "--row", row, "--checkpoint", ckpt,
                       "--load-torque", torque + 30)
    assert code == 0
    assert [line for line in out.splitlines() if line.startswith("overridden")] == [
        f"overridden  --load-torque {torque + 30:g} N m over the file's {torque:g} N m"]
    code, out, _ = run(capsys, schema2_dataset, "--row", row, "--checkpoint", ckpt, "--json",
                       "--load-torque", torque + 30)
    report = json.loads(out)
    assert report["overridden"] == {"load_torque": {"given": torque + 30, "file": torque}}
    assert report["operating"]["from_file"] == []
    np.testing.assert_allclose(report["per_window"]["probabilities"],
                               explicit(torque + 30)["per_window"]["probabilities"],
                               rtol=1e-6)
    # A file made without references: the one line says what is missing and why.
    bare = tmp_path / "bare.h5"
    shutil.copy(schema2_dataset, bare)
    with h5py.File(bare, "a") as f:
        del f["references"]
    line = refused(capsys, bare, "--row", row, "--checkpoint", ckpt)
    assert line.endswith(f"(--reference FILE); {bare} holds no healthy references")
    assert line.startswith("predict: error: --reference: missing: this IAS CNN reads")


def served_scores(ckpt, path, row: int, measure: bool) -> np.ndarray:
    """The network's scores on a row as the torch Dataset serves it (train.py's
    evaluation: the centre crop, the row's stored reference; no noise), measured by the
    file's encoder or not."""
    import torch

    from datasets.torch_dataset import IASDataset
    from models.learned.cnn_diagnoser import CNNDiagnoser
    from models.learned.training import by_record, run_batches

    diag = CNNDiagnoser.from_checkpoint(ckpt, device="cpu")
    pre = load_checkpoint(ckpt)["meta"]["preprocess"]
    ds = IASDataset(path, [row], length=pre["length"], crop="center",
                    normalize=pre["normalize"], scalars=pre["scalars"],
                    record_spectrum=pre["record_spectrum"],
                    healthy_reference=diag.reference(), measure=measure)
    out = run_batches(diag.model_, torch.utils.data.DataLoader(ds, batch_size=4),
                      device=torch.device("cpu"), collect=True)
    return by_record(out)["diagnosis"].scores[0]


def test_a_dataset_row_is_read_as_the_network_was_trained(capsys, cnn_runs,
                                                           schema2_dataset,  # noqa: F811
                                                           tmp_path):
    """A network trained on the measured IAS (data.measured=true) reads a dataset row (the
    true IAS) and its reference through the unit's encoder, as the torch Dataset serves
    them with measure=True; one trained on the true IAS reads them as stored; a recording
    of one's own is read as given. The report says which."""
    row = 5
    served = {(name, measure): served_scores(cnn_runs[name], schema2_dataset, row, measure)
              for name in ("measured", "stored") for measure in (True, False)}
    for name, measure, ias in (("measured", True, "measured by the file's encoder"),
                               ("stored", False, "true IAS")):
        code, out, _ = run(capsys, schema2_dataset, "--row", row, "--checkpoint",
                           cnn_runs[name], "--device", "cpu", "--json")
        assert code == 0
        report = json.loads(out)
        assert report["ias"] == ias
        np.testing.assert_allclose(report["per_window"]["probabilities"],
                                   served[name, measure][None], rtol=1e-5, atol=1e-7)
        code, out, _ = run(capsys, schema2_dataset, "--row", row, "--checkpoint",
                           cnn_runs[name], "--device", "cpu")
        assert f"ias         {ias}" in out.splitlines()
    # The measurement matters: the measured network's scores on the true IAS differ.
    assert np.abs(served["measured", True] - served["measured", False]).max() > 1e-4
    # The same row and reference as files of one's own: read as given (the true IAS here).
    arrays = load_arrays(schema2_dataset, rows=[row], references=True)
    fs, torque = float(arrays["fs"]), float(arrays["operating"][0, 1])
    np.savez(tmp_path / "row.npz", signal=arrays["signals"][0], fs=fs)
    np.savez(tmp_path / "reference.npz", signal=arrays["references"][0], fs=fs)
    code, out, _ = run(capsys, tmp_path / "row.npz", "--checkpoint", cnn_runs["measured"],
                       "--device", "cpu", "--load-torque", torque, "--reference",
                       tmp_path / "reference.npz", "--json")
    assert code == 0
    report = json.loads(out)
    assert report["ias"] == "as given"
    np.testing.assert_allclose(report["per_window"]["probabilities"],
                               served["measured", False][None], rtol=1e-5, atol=1e-7)


def test_a_published_network_reads_a_row_as_its_run_does(capsys, cnn_runs,
                                                         schema2_dataset,  # noqa: F811
                                                         tmp_path):
    """benchmarks/publish_run.py: the network without its training state, beside the
    split and metrics of its run, reads a dataset row to the same probabilities."""
    from tests.conftest import load_benchmark

    publish = load_benchmark("publish_run")
    run_dir = cnn_runs["measured"].parent.parent
    dest = tmp_path / "published"
    assert publish.main([str(run_dir), str(dest)]) == 0
    state = load_checkpoint(dest / "checkpoints" / "best.pt")
    assert "optimizer" not in state and state["config"] == load_checkpoint(
        cnn_runs["measured"])["config"]
    assert (dest / "splits.json").read_bytes() == (run_dir / "splits.json").read_bytes()
    capsys.readouterr()
    reports = []
    for checkpoint in (cnn_runs["measured"], dest / "checkpoints" / "best.pt"):
        code, out, _ = run(capsys, schema2_dataset, "--row", 5, "--checkpoint", checkpoint,
                           "--device", "cpu", "--json")
        assert code == 0
        reports.append(json.loads(out)["per_window"]["probabilities"])
    np.testing.assert_array_equal(reports[0], reports[1])
    # a run that has not finished: refused by name, nothing written
    (tmp_path / "unfinished" / "checkpoints").mkdir(parents=True)
    with pytest.raises(SystemExit):
        publish.main([str(tmp_path / "unfinished"), str(tmp_path / "none")])
    assert "checkpoints/best.pt" in capsys.readouterr().err
    assert not (tmp_path / "none").exists()


def test_a_network_that_averages_healthy_runs_reads_as_many(capsys, schema2_dataset,  # noqa: F811
                                                            tmp_path, torch_one_thread):
    """A network trained with data.reference_runs=2 reads a dataset row against its own
    reference and the next one of its unit at its condition, as it was trained
    (Records.from_arrays(..., runs=2)); a recording of one's own against two --reference
    files; one file is refused by name."""
    from models.learned.cnn_diagnoser import CNNDiagnoser

    run_dir = tmp_path / "averaged"
    train.train(compose_train(schema2_dataset, "data.split.by=unit", "model=wdcnn_small",
                              "data.length=512", "trainer.max_epochs=1",
                              "trainer.patience=null", "+data.record_spectrum={nfft:2048,"
                              "bins:128}", "data.healthy_reference=stored",
                              "+data.reference_runs=2"), run_dir)
    ckpt = run_dir / "checkpoints" / "best.pt"
    capsys.readouterr()  # the training's own lines
    # every record of the fixture is its own unit's: rows 5 and 6 (600 rpm, 100 N m) made
    # one unit's, so that row 5's second run is row 6's reference
    shared = tmp_path / "shared_unit.h5"
    shutil.copyfile(schema2_dataset, shared)
    row = 5
    with h5py.File(shared, "r+") as f:
        assert np.array_equal(f["operating/input_speed_rpm"][[5, 6]], [600.0, 600.0])
        assert np.array_equal(f["operating/load_torque"][[5, 6]], [100.0, 100.0])
        f["records/unit"][6] = f["records/unit"][5]
    schema2_dataset = shared
    arrays = load_arrays(schema2_dataset, references=True)
    records = Records.from_arrays(arrays, rows=[row], runs=2)
    # not vacuous: the row's second run is another record's reference
    assert not np.array_equal(records.references[0, 0], records.references[0, 1])
    diag = CNNDiagnoser.from_checkpoint(ckpt, device="cpu")
    expected = diag.record_outputs(records)[0]
    code, out, _ = run(capsys, schema2_dataset, "--row", row, "--checkpoint", ckpt,
                       "--device", "cpu", "--record-s", "0.4", "--json")
    assert code == 0
    report = json.loads(out)
    assert report["reference_runs"] == 2 and report["reference"].count(";") == 1
    np.testing.assert_allclose(report["per_window"]["probabilities"], expected, rtol=1e-5,
                               atol=1e-7)
    # the same row and its two runs as files of one's own
    fs = float(arrays["fs"])
    np.savez(tmp_path / "row.npz", signal=arrays["signals"][row], fs=fs)
    files = []
    for k, run_signal in enumerate(records.references[0]):
        files.append(tmp_path / f"healthy{k}.npz")
        np.savez(files[-1], signal=run_signal, fs=fs)
    code, out, _ = run(capsys, tmp_path / "row.npz", "--checkpoint", ckpt, "--device", "cpu",
                       "--record-s", "0.4", "--reference", *files, "--json")
    assert code == 0
    np.testing.assert_allclose(json.loads(out)["per_window"]["probabilities"], expected,
                               rtol=1e-5, atol=1e-7)
    line = refused(capsys, tmp_path / "row.npz", "--checkpoint", ckpt, "--record-s", "0.4",
                   "--reference", files[0])
    assert "--reference: 1 file(s): accepted 2" in line and "data.reference_runs = 2" in line
