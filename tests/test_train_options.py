"""train.py's options for the network of issue 39: a learning curve's parts, the checkpoint
chosen across validation SNRs, the compound set decided jointly, a speed-invariant level,
and each input paired with its stored reference. On the fixtures of tests/test_train.py."""
# ruff: noqa: F811 - the fixtures, imported from tests/test_train.py, are the tests' arguments

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

import train
from datasets.store import load_arrays
from models.base import Records
from models.learned.checkpoint import load_checkpoint
from models.learned.cnn_diagnoser import CNNDiagnoser
from tests.conftest import load_benchmark
from tests.test_train import compose_train, learnable, one_thread, schema2_dataset  # noqa: F401


def test_the_learning_curve_trains_each_part_and_draws_it(learnable, tmp_path, capsys):
    """benchmarks/learning_curve.py: a run per part of the training split (records, units,
    all), validation and test the whole split's; every part checked before any run."""
    curve = load_benchmark("learning_curve")
    common = [f"data.paths=[{learnable}]", "data.batch_size=16", "model=wdcnn_small",
              "trainer.max_epochs=1", "trainer.patience=null", "trainer.progress=false",
              "trainer.device=cpu"]
    assert curve.main(["--out", str(tmp_path / "x"), "--records", "100000", *common]) == 2
    assert "train_records = 100000: accepted an integer" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
    out = tmp_path / "curve"
    assert curve.main(["--out", str(out), "--records", "20", "40", "--units", "30",
                       *common]) == 0
    result = json.loads((out / "learning_curve.json").read_text())
    full = len(json.loads((out / "all" / "splits.json").read_text())["train"])
    assert [p["n_train_records"] for p in result["records"]] == [20, 40]
    # a file without units counts each record as one
    assert result["units"][0]["n_train_units"] == result["units"][0]["n_train_records"] == 30
    assert result["all"]["n_train_records"] == full > 40
    vals = {json.dumps(json.loads((out / p / "splits.json").read_text())["val"])
            for p in ("records_20", "units_30", "all")}
    assert len(vals) == 1  # the same validation records at every point
    for p in result["records"] + result["units"] + [result["all"]]:
        assert 0.0 <= p["val_exact_match"] <= 1.0 and p["best_epoch"] == 1
    assert result["slope_per_doubling"] == pytest.approx(
        (result["all"]["val_exact_match"] - result["records"][1]["val_exact_match"])
        / np.log2(full / 40))
    assert (out / "learning_curve.png").stat().st_size > 0


def test_the_checkpoint_can_be_chosen_across_validation_snrs(learnable, tmp_path):
    """data.val_snr_db: the same validation records at each SNR; each one's loss and exact
    match in metrics.csv, the monitored val_loss their mean, and the best epoch the one
    whose mean is lowest; a bad list is refused naming the field before any work."""
    cfg = compose_train(learnable, "model=wdcnn_small", "trainer.max_epochs=3",
                        "trainer.patience=null", "data.val_snr_db=[null,0.0,-10.0]")
    summary = train.train(cfg, tmp_path)
    rows = train.read_metrics(tmp_path / "metrics.csv")
    for row in rows:
        parts = [row[f"val_loss@{name}"] for name in ("clean", "0dB", "-10dB")]
        assert row["val_loss"] == pytest.approx(np.mean(parts), rel=1e-12)
        assert row["val_loss@-10dB"] > row["val_loss@clean"]
    assert summary["best_epoch"] == 1 + int(np.argmin([r["val_loss"] for r in rows]))
    for bad in ("[]", "[0.0,0.0]", "[loud]"):
        with pytest.raises(train.ConfigError, match=r"data.val_snr_db = .*: accepted null or "
                           "a list of distinct SNRs"):
            train.build_data(compose_train(learnable, f"data.val_snr_db={bad}"))


@pytest.mark.parametrize("winner", [pytest.param(None, marks=pytest.mark.slow), "joint"],
                         ids=["as-checked", "joint-wins"])  # the joint branch in the default suite
def test_the_benchmark_decides_the_cnn_s_compound_set_jointly_where_validation_says(
        learnable, tmp_path, capsys, monkeypatch, winner):
    """--cnn-joint: at each SNR, joint_check on the run's validation records (halves by
    unit) in the row; where the joint decision wins, the CNN's test kinds are the ones a
    JointDecision fitted on every validation record decides; else its thresholds'. (The
    second case makes the joint decision win, so that its branch is always run.)"""
    from models.learned import joint as joint_module
    from models.learned.cnn_diagnoser import CNNDiagnoser
    from models.learned.joint import JointDecision

    if winner is not None:
        real = joint_module.joint_check
        monkeypatch.setattr(joint_module, "joint_check",
                            lambda *a, **k: {**real(*a, **k), "best": winner})

    cfg = compose_train(learnable, "model=wdcnn_small", "trainer.max_epochs=2",
                        "trainer.patience=null")
    train.train(cfg, tmp_path)
    best = str(tmp_path / "checkpoints" / "best.pt")
    bench = load_benchmark("diagnosis")
    out = tmp_path / "bench"
    args = ["--data", str(learnable), "--out", str(out), "--methods", "cnn",
            "--cnn-checkpoint", best, "--cnn-tune-snr", "matched", "--snr", "inf", "0",
            "--no-operating-split", "--cnn-joint"]
    assert bench.main(args) == 0
    rows = json.loads((out / "results.json").read_text())
    predictions = np.load(out / "predictions.npz")
    splits = json.loads((tmp_path / "splits.json").read_text())
    data = load_arrays(learnable)
    val, test = np.asarray(splits["val"]), np.asarray(splits["test"])
    diag = CNNDiagnoser.from_checkpoint(best, device="cpu")
    for row in rows:
        check = row["joint_check"]
        assert set(check["exact_match"]) == {"joint", "thresholds"}
        assert check["best"] in ("joint", "thresholds")
        if winner is not None:
            assert check["best"] == winner
        snr = row["snr_db"]
        scores = predictions[f"{row['split']}/cnn/{snr:g}/scores"]
        kinds = predictions[f"{row['split']}/cnn/{snr:g}/kinds"]
        if check["best"] == "joint":
            val_scores = diag.record_outputs(bench.noisy(Records.from_arrays(data, val), snr,
                                                         2, val))[0]
            expected = JointDecision().fit(val_scores, data["kinds"][val]).decide(scores)
        else:
            expected = scores > np.asarray(row["thresholds"])
        np.testing.assert_array_equal(kinds, expected)
        assert row["exact_match"] == pytest.approx(
            np.all(kinds == data["kinds"][test].astype(bool), axis=1).mean())
    with pytest.raises(SystemExit):
        bench.main(["--data", str(learnable), "--out", str(out), "--methods", "cnn",
                    "--cnn-joint", "--snr", "inf", "--no-operating-split"])
    assert "--cnn-joint: accepted with --cnn-checkpoint" in capsys.readouterr().err


def test_the_level_against_the_reference_trains_and_is_refused_without_one(
        schema2_dataset, tmp_path, learnable):
    """data.scalars=[log_rms_re_reference] reads each record's stored reference: a run with
    it trains and its items carry the number; without a stored reference it is refused
    before any work, naming both settings."""
    reading = ("data.split.by=unit", "model=wdcnn_small", "data.length=512",
               "+data.record_spectrum={nfft:2048,bins:128}", "data.healthy_reference=stored",
               "data.scalars=[log_rms_re_reference]", "trainer.max_epochs=1",
               "trainer.patience=null")
    cfg = compose_train(schema2_dataset, *reading)
    data = train.build_data(cfg)
    item = data["train"][0]
    assert item["scalars"].shape == (1,) and torch.isfinite(item["scalars"]).all()
    train.train(cfg, tmp_path)
    assert (tmp_path / "test_metrics.json").is_file()
    with pytest.raises(train.ConfigError, match=r"data.scalars = \[..., "
                       r"'log_rms_re_reference'\] reads each record's own reference: accepted "
                       "with data.healthy_reference=stored"):
        train.build_data(compose_train(learnable, "data.scalars=[log_rms_re_reference]"))


def test_a_run_whose_inputs_pair_each_window_with_its_reference_s(schema2_dataset, tmp_path):
    """data.reference_channel: each item a pair (2, L), the record's window standardized and
    its stored reference's window at the same place on the record's scale; the network
    gets in_channels 2; a diagnoser from the checkpoint scores the test split as train.py
    did; refused, naming both settings, without a stored reference."""
    from datasets.features import to_length

    reading = ("data.split.by=unit", "model=wdcnn_small", "data.length=512",
               "+data.record_spectrum={nfft:2048,bins:128}", "data.healthy_reference=stored",
               "data.reference_channel=true", "trainer.max_epochs=1", "trainer.patience=null")
    cfg = compose_train(schema2_dataset, *reading)
    data = train.build_data(cfg)
    item = data["test"][0]
    assert item["signal"].shape == (2, 512)
    x = item["signal"].numpy().astype(np.float64)
    assert x[0].mean() == pytest.approx(0.0, abs=1e-5) and x[0].std() == pytest.approx(1.0,
                                                                                      rel=1e-4)
    # the second channel: the reference's centre window, its mean off, over the record's std
    ds = data["test"]
    record = int(ds.records[0])
    _, measured, reference = ds._measured(record)
    n = int(ds.record_lengths[0])
    ref = to_length(np.asarray(reference, np.float64), n)
    rec = to_length(np.asarray(measured, np.float64), n)
    start = (n - 512) // 2
    r, w = ref[start:start + 512], rec[start:start + 512]
    np.testing.assert_allclose(x[1], (r - r.mean()) / w.std(), rtol=1e-4, atol=1e-5)
    train.train(cfg, tmp_path)
    best = tmp_path / "checkpoints" / "best.pt"
    meta = load_checkpoint(best)["meta"]
    assert meta["net"]["in_channels"] == 2 and meta["preprocess"]["reference_channel"] is True
    diag = CNNDiagnoser.from_checkpoint(best, device="cpu")
    saved = np.load(tmp_path / "test_predictions.npz")
    records = Records.from_arrays(load_arrays(schema2_dataset, references=True),
                                  saved["record"])
    np.testing.assert_allclose(diag.record_outputs(records)[0], saved["scores"], rtol=1e-4,
                               atol=1e-6)
    with pytest.raises(train.ConfigError, match="data.reference_channel = true pairs each "
                       "input with its record's own reference: accepted with "
                       "data.healthy_reference=stored"):
        train.build_data(compose_train(schema2_dataset, "data.split.by=unit",
                                       "data.reference_channel=true"))


def test_a_run_whose_reference_averages_several_healthy_runs(schema2_dataset, tmp_path):
    """data.reference_runs: each item's residual row against the averaged spectrum of its
    unit's healthy runs at its condition; the checkpoint carries the count, a diagnoser from
    it scores the test split as train.py did given Records of as many runs, and refuses
    Records of one; refused, naming both settings, without a stored reference."""
    from datasets.healthy_reference import reference_runs

    reading = ("data.split.by=unit", "model=wdcnn_small", "data.length=512",
               "+data.record_spectrum={nfft:2048,bins:128}", "data.healthy_reference=stored",
               "+data.reference_runs=2", "trainer.max_epochs=1", "trainer.patience=null")
    cfg = compose_train(schema2_dataset, *reading)
    data = train.build_data(cfg)
    ds = data["test"]
    record = int(ds.records[0])
    table = ds.table
    expected = reference_runs(table.unit_group, np.column_stack(
        [table.input_speed_rpm, table.load_torque]), 2, rows=[record])[0]
    np.testing.assert_array_equal(ds._runs[record], expected)
    _, measured, runs = ds._measured(record)
    assert runs.shape == (2, measured.size)
    np.testing.assert_array_equal(runs[1], ds.read_reference(int(expected[1])))  # clean
    train.train(cfg, tmp_path)
    best = tmp_path / "checkpoints" / "best.pt"
    assert load_checkpoint(best)["meta"]["preprocess"]["reference_runs"] == 2
    diag = CNNDiagnoser.from_checkpoint(best, device="cpu")
    saved = np.load(tmp_path / "test_predictions.npz")
    arrays = load_arrays(schema2_dataset, references=True)
    records = Records.from_arrays(arrays, saved["record"], runs=2)
    assert records.references.shape[1] == 2
    np.testing.assert_allclose(diag.record_outputs(records)[0], saved["scores"], rtol=1e-4,
                               atol=1e-6)
    with pytest.raises(ValueError, match="this network averages 2 healthy run"):
        diag.record_outputs(Records.from_arrays(arrays, saved["record"]))
    with pytest.raises(train.ConfigError, match="data.reference_runs = 2 averages stored "
                       "healthy runs: accepted with data.healthy_reference=stored"):
        train.build_data(compose_train(schema2_dataset, "data.split.by=unit",
                                       "+data.reference_runs=2"))


def test_extra_training_records_never_come_from_a_unit_validated_or_tested_on(
        schema2_dataset, tmp_path):
    """data.extra_train_paths: a file's records join the training split, but for those of
    the split's validation and test units (a copy of the file: its own units again)."""
    import shutil

    extra = tmp_path / "more.h5"
    shutil.copy(schema2_dataset, extra)
    cfg = compose_train(schema2_dataset, "data.split.by=unit", "model=wdcnn_small",
                        "data.length=512", f"+data.extra_train_paths=[{extra}]",
                        "trainer.max_epochs=1", "trainer.patience=null")
    data = train.build_data(cfg)
    splits, n = data["splits"], len(load_arrays(schema2_dataset)["index"])
    # the copy's records of the training units, and only those
    np.testing.assert_array_equal(np.sort(splits["extra_train"]), np.sort(splits["train"]) + n)
    assert len(data["train"]) == 2 * splits["train"].size
    train.train(cfg, tmp_path / "run")
    saved = json.loads((tmp_path / "run" / "splits.json").read_text())
    assert saved["extra_train_paths"] == [str(extra)] and saved["paths"] == [
        str(schema2_dataset)]
    assert sorted(saved["extra_train"]) == sorted(splits["extra_train"].tolist())
    with pytest.raises(train.ConfigError, match="data.extra_train_paths: .* is no file"):
        train.build_data(compose_train(schema2_dataset, "data.split.by=unit",
                                       f"+data.extra_train_paths=[{tmp_path / 'none.h5'}]"))


def test_a_plateau_schedule_trains_until_its_floor_has_had_its_patience(learnable, tmp_path):
    """optimizer.scheduler=plateau: the LR comes down on each plateau of the monitor and
    the run stops at the floor (a plateau criterion, not a fixed number of epochs); its
    settings are refused naming the field, before any work."""
    for bad, message in (("factor:1.5", "optimizer.plateau.factor = 1.5: accepted 0 <"),
                         ("patience:0", "optimizer.plateau.patience = 0: accepted an"),
                         ("min_lr:0.1", "optimizer.plateau.min_lr = 0.1: accepted 0 <")):
        # (optimizer.lr is 3e-3 here)
        cfg = compose_train(learnable, "model=wdcnn_small", "optimizer.scheduler=plateau",
                            f"+optimizer.plateau={{{bad}}}")
        with pytest.raises(train.ConfigError, match=message):
            train.train(cfg, tmp_path / "refused")
        assert not (tmp_path / "refused" / "metrics.csv").exists()
    # min_delta large: no epoch beats the first for the run, so it ends at the floor
    cfg = compose_train(learnable, "model=wdcnn_small", "optimizer.scheduler=plateau",
                        "+optimizer.plateau={factor:0.5,patience:1,min_lr:7.5e-4}",
                        "trainer.max_epochs=40", "trainer.patience=null",
                        "trainer.min_delta=100.0", "trainer.monitor=val_macro_f1")
    summary = train.train(cfg, tmp_path / "run")
    rows = train.read_metrics(tmp_path / "run" / "metrics.csv")
    lrs = [r["lr"] for r in rows]
    assert lrs[0] == pytest.approx(3e-3) and lrs[-1] == pytest.approx(7.5e-4)
    assert all(a >= b for a, b in zip(lrs, lrs[1:], strict=False))  # it only comes down
    assert summary["plateau_reached"] and summary["stopped_early"] and len(rows) < 40
    assert summary["epochs_run"] == len(rows)


@pytest.mark.slow  # three trainings (about 30 s)
def test_the_learning_curve_reads_points_trained_already_and_a_finished_whole_run(
        learnable, tmp_path, capsys, monkeypatch):
    """A curve run again trains nothing; --all-run reads a finished run of the whole split
    as the last point, and refuses one of another split."""
    curve = load_benchmark("learning_curve")
    common = [f"data.paths=[{learnable}]", "data.batch_size=16", "model=wdcnn_small",
              "trainer.max_epochs=1", "trainer.patience=null", "trainer.progress=false",
              "trainer.device=cpu"]
    whole = tmp_path / "whole"
    train.train(curve.compose_train(common), whole)
    out = tmp_path / "curve"
    assert curve.main(["--out", str(out), "--records", "20", "--units", "--all-run",
                       str(whole), *common]) == 0
    first = json.loads((out / "learning_curve.json").read_text())
    assert first["all"]["run_dir"] == str(whole) and not (out / "all").exists()
    trained = []
    monkeypatch.setattr(train, "train", lambda *a, **k: trained.append(a))
    assert curve.main(["--out", str(out), "--records", "20", "--units", "--all-run",
                       str(whole), *common]) == 0
    assert trained == [] and json.loads((out / "learning_curve.json").read_text()) == first
    other = tmp_path / "other"
    monkeypatch.undo()
    train.train(curve.compose_train([*common, "data.split.seed=5"]), other)
    capsys.readouterr()
    assert curve.main(["--out", str(tmp_path / "x"), "--records", "20", "--units",
                       "--all-run", str(other), *common]) == 2
    assert "its train records are not the curve's" in capsys.readouterr().err
