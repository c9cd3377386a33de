"""benchmarks/diagnosis.py tests a train.py checkpoint on that run's own test split."""

import json

import numpy as np
import pytest

from tests.conftest import load_benchmark


def _run(tmp_path, paths, by="record", name="run"):
    run = tmp_path / name
    (run / "checkpoints").mkdir(parents=True)
    (run / "checkpoints" / "best.pt").write_bytes(b"")
    (run / "splits.json").write_text(json.dumps(
        {"paths": [str(p) for p in paths], "by": by,
         "train": [0, 2, 3, 5], "val": [4], "test": [1, 6]}))
    return run / "checkpoints" / "best.pt"


def test_the_checkpoints_run_splits_are_used(tmp_path):
    data = tmp_path / "d.h5"
    split = load_benchmark("diagnosis").checkpoint_splits(_run(tmp_path, [data]), data)
    np.testing.assert_array_equal(split["test"], [1, 6])
    np.testing.assert_array_equal(split["train"], [0, 2, 3, 5])
    assert split["test"].dtype == np.int64


def test_a_checkpoint_of_another_dataset_or_without_splits_is_refused(tmp_path):
    bench = load_benchmark("diagnosis")
    checkpoint = _run(tmp_path, [tmp_path / "other.h5"])
    with pytest.raises(ValueError, match="trained on .*other.h5.*not on --data"):
        bench.checkpoint_splits(checkpoint, tmp_path / "d.h5")
    (tmp_path / "run" / "splits.json").unlink()
    with pytest.raises(ValueError, match="no splits.json"):
        bench.checkpoint_splits(checkpoint, tmp_path / "d.h5")


def test_the_operating_split_takes_a_run_split_by_operating_condition(tmp_path):
    bench = load_benchmark("diagnosis")
    data = tmp_path / "d.h5"
    checkpoint = _run(tmp_path, [data], by="operating")
    np.testing.assert_array_equal(bench.checkpoint_splits(checkpoint, data, "operating")["test"],
                                  [1, 6])
    with pytest.raises(ValueError, match="split the records by 'operating'; accepted a run "
                                         "with data.split.by=record"):
        bench.checkpoint_splits(checkpoint, data)
    with pytest.raises(SystemExit):  # refused before any work, by argparse
        bench.main(["--data", str(data), "--cnn-operating-checkpoint",
                    str(_run(tmp_path, [data], name="run2"))])


def test_a_hop_without_a_checkpoint_or_below_one_is_refused(tmp_path, capsys):
    bench = load_benchmark("diagnosis")
    data = tmp_path / "d.h5"
    for argv in (["--cnn-hop", "256"],
                 ["--cnn-hop", "0", "--cnn-checkpoint", str(_run(tmp_path, [data]))]):
        with pytest.raises(SystemExit):
            bench.main(["--data", str(data), *argv])
        assert "--cnn-hop" in capsys.readouterr().err


def test_whole_records_need_a_checkpoint_whose_network_takes_any_length(tmp_path, capsys):
    import torch

    from models.base import Records
    from models.learned.cnn_diagnoser import CNNDiagnoser

    bench = load_benchmark("diagnosis")
    data = tmp_path / "d.h5"
    rng = np.random.default_rng(0)
    records = Records(10.0 + rng.standard_normal((8, 1024)), 5120.0)
    labels = {"kinds": rng.random((8, 6)) < 0.5}
    net = {"first_kernel": 32, "first_stride": 8, "channels": (8, 16, 16, 16),
           "spectrum_bins": 64, "spectrum_channels": (4, 4)}
    with torch.random.fork_rng():
        fixed = CNNDiagnoser(epochs=1, device="cpu", val_fraction=0, net=net) \
            .fit(records, labels)
        free = CNNDiagnoser(epochs=1, device="cpu", val_fraction=0,
                            net={**net, "spectrum_segment": 256}).fit(records, labels)
    checkpoint = _run(tmp_path, [data])
    free.save(checkpoint)
    bench.takes_any_length(checkpoint)  # accepted
    fixed.save(checkpoint)
    with pytest.raises(ValueError, match="--cnn-whole: .*best.pt takes inputs of exactly "
                                         "1024 samples"):
        bench.takes_any_length(checkpoint)
    for argv in (["--cnn-whole"], ["--cnn-whole", "--cnn-checkpoint", str(checkpoint)],
                 ["--cnn-whole", "--cnn-hop", "256", "--cnn-checkpoint", str(checkpoint)]):
        with pytest.raises(SystemExit):  # refused before any work, by argparse
            bench.main(["--data", str(data), *argv])
        assert "--cnn-whole" in capsys.readouterr().err


def test_validation_scoring_fits_on_training_alone_and_needs_a_checkpoint(tmp_path, capsys):
    bench = load_benchmark("diagnosis")
    split = {"train": np.array([0, 2, 3, 5]), "val": np.array([4]), "test": np.array([1, 6])}
    fit, score = bench.fit_and_score(split)
    np.testing.assert_array_equal(fit, [0, 2, 3, 5, 4])
    np.testing.assert_array_equal(score, [1, 6])
    fit, score = bench.fit_and_score(split, on_validation=True)
    np.testing.assert_array_equal(fit, [0, 2, 3, 5])
    np.testing.assert_array_equal(score, [4])
    # the schema-2.1 benchmark's: the baselines fit where the CNN trains, scored on test
    fit, score = bench.fit_and_score(split, fit_on="train")
    np.testing.assert_array_equal(fit, [0, 2, 3, 5])
    np.testing.assert_array_equal(score, [1, 6])
    with pytest.raises(ValueError, match="fit_on = 'val': accepted one of"):
        bench.fit_and_score(split, fit_on="val")
    with pytest.raises(SystemExit):
        bench.main(["--data", str(tmp_path / "d.h5"), "--on-validation"])
    assert "--on-validation" in capsys.readouterr().err


def test_retuning_thresholds_needs_a_checkpoint_and_the_test_split(tmp_path, capsys):
    bench = load_benchmark("diagnosis")
    data = tmp_path / "d.h5"
    checkpoint = str(_run(tmp_path, [data]))
    for argv in (["--cnn-tune-snr", "0"],
                 ["--cnn-tune-snr", "0", "--cnn-checkpoint", checkpoint, "--on-validation"]):
        with pytest.raises(SystemExit):  # refused by argparse, before the data is read
            bench.main(["--data", str(data), *argv])
        assert "--cnn-tune-snr: accepted with --cnn-checkpoint" in capsys.readouterr().err


def test_an_ensemble_needs_a_checkpoint_and_runs_on_its_split(tmp_path, capsys):
    bench = load_benchmark("diagnosis")
    data = tmp_path / "d.h5"
    first = str(_run(tmp_path, [data]))
    other = _run(tmp_path, [data], name="other")
    (other.parent.parent / "splits.json").write_text(json.dumps(
        {"paths": [str(data)], "by": "record", "train": [0, 2, 3, 4], "val": [5],
         "test": [1, 6]}))
    for argv, message in ((["--cnn-ensemble-with", first],
                           "--cnn-ensemble-with: accepted with --cnn-checkpoint"),
                          (["--cnn-checkpoint", first, "--cnn-ensemble-with", str(other)],
                           "split the records otherwise than --cnn-checkpoint's")):
        with pytest.raises(SystemExit):  # refused before the data is read
            bench.main(["--data", str(data), *argv])
        assert message in capsys.readouterr().err


class _SpyBaseline:
    """A baseline that keeps what it was fitted on and answers 'inner-race waviness'."""

    def __init__(self):
        self.fitted_on = []

    def fit(self, records, labels):
        self.fitted_on.append(records.signals.copy())
        return self

    def predict(self, records):
        from models.base import Diagnosis

        kinds = np.zeros((len(records.signals), 6), dtype=bool)
        kinds[:, 0] = True
        return Diagnosis(kinds=kinds, scores=kinds.astype(float),
                         contributions=kinds.astype(float))


def _split_data(n=12, samples=512):
    rng = np.random.default_rng(3)
    t = np.arange(samples) / 1000.0
    signals = (100.0 + rng.uniform(0.5, 2.0, (n, 1)) * np.sin(2 * np.pi * 37.0 * t)
               + 0.1 * rng.standard_normal((n, samples)))
    kinds = rng.random((n, 6)) < 0.4
    return {"signals": signals, "fs": 1000.0, "operating": np.tile([1200.0, 50.0], (n, 1)),
            "kinds": kinds, "contributions": kinds / np.maximum(kinds.sum(1, keepdims=True), 1),
            "base_case": None}


@pytest.mark.parametrize("fit", ["matched", "clean"])
def test_the_baselines_fit_at_each_scored_snr_unless_told_clean(monkeypatch, fit):
    """--baselines-fit matched: one fit per SNR, on the fit records with noise at that SNR
    (measured on the noise itself) of a stream other than the test's; clean: one clean fit."""
    from types import SimpleNamespace

    bench = load_benchmark("diagnosis")
    spy = _SpyBaseline()
    monkeypatch.setattr(bench, "methods",
                        lambda case, args, checkpoints=(), *more: {"envelope": spy})
    data = _split_data()
    train, test = np.arange(8), np.arange(8, 12)
    args = SimpleNamespace(baselines_fit=fit, seed=0, cnn_tune_snr=None, cnn_joint=False,
                           noise_on="record",
                           on_validation=False, threshold="accuracy")
    snrs = [np.inf, 10.0, 0.0]
    rows = bench.run_split(data, train, test, args, snrs, "record")
    clean = data["signals"][train]
    if fit == "clean":
        assert len(spy.fitted_on) == 1
        np.testing.assert_array_equal(spy.fitted_on[0], clean)
        assert [r["fit_snr_db"] for r in rows] == [np.inf] * 3
        assert "on the clean fit records" in bench.table(rows)
        return
    assert len(spy.fitted_on) == len(snrs)
    np.testing.assert_array_equal(spy.fitted_on[0], clean)
    fluct = clean - clean.mean(axis=1, keepdims=True)
    for snr, fitted in zip(snrs[1:], spy.fitted_on[1:], strict=True):
        noise = fitted - clean
        measured = 10 * np.log10(np.sum(fluct ** 2) / np.sum(noise ** 2))
        assert abs(measured - snr) < 0.5
        test_stream = bench.noisy(bench.Records(clean, 1000.0, None), snr, args.seed + 1,
                                  train).signals - clean
        assert abs(np.corrcoef(noise.ravel(), test_stream.ravel())[0, 1]) < 0.1
    assert [r["fit_snr_db"] for r in rows] == snrs
    assert {r["threshold"] for r in rows} == {"accuracy"}
    assert "at each row's SNR" in bench.table(rows)


def test_an_unknown_baselines_fit_is_refused(tmp_path, capsys):
    bench = load_benchmark("diagnosis")
    with pytest.raises(SystemExit):  # refused by argparse, before the data is read
        bench.main(["--data", str(tmp_path / "d.h5"), "--baselines-fit", "noisy"])
    assert "--baselines-fit" in capsys.readouterr().err


def test_each_rows_threshold_criterion_is_that_of_whatever_set_the_thresholds():
    from types import SimpleNamespace

    bench = load_benchmark("diagnosis")
    args = SimpleNamespace(threshold="accuracy")
    assert bench.threshold_criterion("coherence", (), None, args) == "accuracy"
    assert bench.threshold_criterion("cnn", ["best.pt"], np.arange(3), args) == "accuracy"
    assert bench.threshold_criterion("cnn", ["best.pt"], None, args) == "f1, set by train.py"
    assert bench.threshold_criterion("cnn", (), None, args) == "f1, set by CNNDiagnoser.fit"


def test_each_row_splits_its_exact_match_by_same_part_compound(monkeypatch):
    """The spy calls inner-race waviness everywhere and nothing else: right only where that
    is the whole truth."""
    from types import SimpleNamespace

    from models.metrics import same_part_compound

    bench = load_benchmark("diagnosis")
    monkeypatch.setattr(bench, "methods",
                        lambda case, args, checkpoints=(), *more: {"envelope": _SpyBaseline()})
    data = _split_data(n=16)
    data["kinds"][8:] = False
    data["kinds"][8:10, [0, 3]] = True   # inner-race waviness and spall: same part, wrong
    data["kinds"][10:13, 0] = True       # the waviness alone: right
    args = SimpleNamespace(baselines_fit="clean", seed=0, cnn_tune_snr=None, cnn_joint=False,
                           noise_on="record",
                           on_validation=False, threshold="f1")
    row, = bench.run_split(data, np.arange(8), np.arange(8, 16), args, [np.inf], "record")
    assert same_part_compound(data["kinds"][8:]).sum() == 2
    assert row["by_compound"]["same_part"] == {"records": 2, "exact_match": 0.0}
    assert row["by_compound"]["other"] == {"records": 6, "exact_match": 0.5}
    assert "| record | envelope | clean | 0.000 (2) | 0.500 (6) |" in bench.table([row])


class _SpyCNN(_SpyBaseline):
    """A checkpoint's CNN stand-in: keeps the validation records its network read for its
    thresholds (the benchmark tunes them on those scores), and their SNR, measured on the
    noise itself."""

    def __init__(self):
        super().__init__()
        self.tuned_on = []
        self.thresholds_ = np.full(6, 0.5)

    def record_outputs(self, records):
        self.tuned_on.append(records.signals.copy())
        return np.full((len(records.signals), 6), 0.5), np.zeros((len(records.signals), 6))


@pytest.mark.parametrize("tune", ["matched", 0.0])
def test_the_cnn_thresholds_are_tuned_at_each_scored_snr_when_matched(monkeypatch, tune):
    """matched: one tuning per scored SNR, on the validation records with noise at that
    SNR; a number: one tuning at that SNR for every row. The thresholds are tuned on the
    validation records alone: what the network reads for them, and their labels."""
    from types import SimpleNamespace

    from models.learned import training

    bench = load_benchmark("diagnosis")
    spy = _SpyCNN()
    monkeypatch.setattr(bench, "methods", lambda case, args, checkpoints=(), *more: {"cnn": spy})
    labels = []  # the labels each tuning is given
    monkeypatch.setattr(training, "tuned_thresholds",
                        lambda scores, kinds, criterion: labels.append(np.array(kinds))
                        or np.full(6, 0.5))
    data = _split_data(n=16)
    data["signals"] += 10.0 * np.arange(16)[:, None]  # each record told by its offset
    train, val, test = np.arange(8), np.arange(8, 12), np.arange(12, 16)
    args = SimpleNamespace(baselines_fit="matched", seed=0, cnn_tune_snr=tune, cnn_joint=False,
                           noise_on="record", on_validation=True, threshold="accuracy",
                           baselines_fit_on="train+val")
    snrs = [np.inf, 10.0, 0.0]
    seen = []
    rows = bench.run_split(data, train, test, args, snrs, "unit", ["best.pt"], val,
                           on_row=seen.append)
    assert seen == rows and len(rows) == len(snrs)
    clean = data["signals"][val]
    fluct = clean - clean.mean(axis=1, keepdims=True)

    def snr_of(tuned):
        noise = tuned - clean
        return np.inf if not noise.any() else 10 * np.log10(np.sum(fluct ** 2)
                                                            / np.sum(noise ** 2))
    # the validation records are read once at each SNR tuned at, and, scored on validation,
    # at each row's SNR for its threshold check (thresholds fitted on halves by unit)
    # (each SNR's reading once: kept for the thresholds and the check alike)
    expected = snrs if tune == "matched" else [tune, *(s for s in snrs if s != tune)]
    assert len(spy.tuned_on) == len(expected)
    for tuned, snr in zip(spy.tuned_on, expected, strict=True):
        assert snr_of(tuned) == snr if np.isinf(snr) else abs(snr_of(tuned) - snr) < 0.5
    for tuned in spy.tuned_on:  # no test id among them
        read = [int(np.argmin(np.mean((data["signals"] - x) ** 2, axis=1))) for x in tuned]
        assert read == val.tolist() and not set(read) & set(test.tolist())
    whole = [kinds for kinds in labels if len(kinds) == len(val)]  # the rows' thresholds
    assert len(whole) == len(snrs if tune == "matched" else [tune])
    for kinds in whole:
        np.testing.assert_array_equal(kinds, data["kinds"][val])
        assert not np.array_equal(kinds, data["kinds"][test])
    for kinds in labels:  # the checks' halves: validation rows only
        assert all(any(np.array_equal(k, v) for v in data["kinds"][val]) for k in kinds)
    assert all(r["threshold_check"] is not None for r in rows)
    assert [r["thresholds_tuned_snr_db"] for r in rows] == (
        snrs if tune == "matched" else [tune] * 3)
    assert rows[0]["thresholds_tuned_on"] == (
        "validation at each row's SNR, read as scored" if tune == "matched"
        else "validation at 0.0 dB, read as scored")


def test_cnn_tune_snr_takes_a_number_or_matched(tmp_path, capsys):
    bench = load_benchmark("diagnosis")
    assert bench.tune_snr("matched") == "matched"
    assert bench.tune_snr("inf") == np.inf and bench.tune_snr("-5") == -5.0
    with pytest.raises(SystemExit):  # refused by argparse, before the data is read
        bench.main(["--data", str(tmp_path / "d.h5"), "--cnn-tune-snr", "loud"])
    assert "'loud': accepted an SNR in dB (inf: clean) or 'matched'" in capsys.readouterr().err


def test_operating_split_only_refuses_the_first_splits_options(tmp_path, capsys):
    bench = load_benchmark("diagnosis")
    for extra in (["--no-operating-split"], ["--cnn-checkpoint", "best.pt"]):
        with pytest.raises(SystemExit):  # refused before the data is read
            bench.main(["--data", str(tmp_path / "d.h5"), "--operating-split-only", *extra])
        assert "--operating-split-only: accepted without" in capsys.readouterr().err
    # the operating split's own checkpoint read on its validation records (1000 rpm): the
    # options pass, and the checkpoint is looked for (it has no run here)
    with pytest.raises(SystemExit):
        bench.main(["--data", str(tmp_path / "d.h5"), "--operating-split-only",
                    "--on-validation", "--cnn-operating-checkpoint", "best.pt"])
    err = capsys.readouterr().err
    assert "accepted without" not in err and "best.pt: no splits.json" in err


def test_the_threshold_criterion_is_checked_on_halves_of_validation_split_by_unit():
    bench = load_benchmark("diagnosis")
    rng = np.random.default_rng(0)
    n = 200
    kinds = rng.random((n, 6)) < 0.2
    # the scores tell the truth apart, with noise: any sensible threshold works
    scores = np.clip(kinds * 0.6 + 0.2 + 0.15 * rng.standard_normal((n, 6)), 0, 1)
    units = np.repeat(np.arange(10), 20)
    out = bench.threshold_check(scores, kinds, units, seed=1)
    assert sum(out["halves"]) == n and out["halves"][0] == 100  # 5 units a side
    assert out["best"] in ("accuracy", "f1")
    for value in out["exact_match"].values():
        assert 0.5 < value <= 1.0
    # accuracy-best thresholds score the exact match no worse on average here, where
    # F1-best ones trade precision for recall on rare kinds
    assert out["exact_match"]["accuracy"] >= out["exact_match"]["f1"] - 0.05
