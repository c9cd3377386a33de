"""benchmarks/diagnosis.py on a schema-2 file, end to end: split by unit, noise on each
record's own healthy reference, the tree baseline and the coherence baseline reading the
references, the CNN's calibration on its run's validation records."""

import hashlib
import json

import numpy as np
import pytest

import train
from tests.conftest import load_benchmark
from tests.test_train import compose_train, schema2_dataset  # noqa: F401 - a fixture


def sha256(path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _ece(p, y, bins=15):
    """The expected calibration error written out: 15 equal-width bins, a probability on
    an edge in the bin below, each bin's |mean probability - share of positives| weighted
    by its share of the (record, kind) pairs."""
    p, y = np.ravel(p), np.ravel(y).astype(float)
    b = np.clip(np.ceil(p * bins).astype(int) - 1, 0, bins - 1)
    return sum(abs(p[b == k].mean() - y[b == k].mean()) * np.sum(b == k)
               for k in np.unique(b)) / p.size


def test_the_schema_2_benchmark_runs_with_every_method(schema2_dataset, tmp_path,  # noqa: F811
                                                       torch_one_thread, monkeypatch):
    import inspect

    run = tmp_path / "run"
    # The CNN reads each record against its own stored healthy reference, as the
    # benchmark's recipe does (data=benchmark_schema2).
    train.train(compose_train(schema2_dataset, "data.split.by=unit", "model=wdcnn_small",
                              "data.length=512", "+data.record_spectrum={nfft:2048,bins:128}",
                              "data.healthy_reference=stored", "data.measured=true",
                              "trainer.max_epochs=1", "trainer.patience=null"), run)
    bench = load_benchmark("diagnosis")
    calibrated, scored = bench.calibrated, {}

    def spy(*args, **kwargs):  # the CNN's test scores and truth at each SNR
        given = inspect.signature(calibrated).bind(*args, **kwargs).arguments
        scored[given["snr"]] = (given["diagnosis"].scores,
                                given["data"]["kinds"][given["test"]])
        return calibrated(*args, **kwargs)
    monkeypatch.setattr(bench, "calibrated", spy)
    out = tmp_path / "bench"
    assert bench.main(["--data", str(schema2_dataset), "--out", str(out), "--split-by", "unit",
                       "--cnn-checkpoint", str(run / "checkpoints/best.pt"), "--cnn-hop", "256",
                       # envelope: its features need records longer than these 0.4 s
                       "--methods", "cnn", "coherence", "trees",
                       "--noise-on", "reference", "--snr", "inf", "0", "--measured",
                       "--coherence-orders", "dataset",
                       "--nperseg", "256", "--no-operating-split"]) == 0
    rows = json.loads((out / "results.json").read_text())
    # The table regenerates from the JSON, byte for byte.
    assert bench.table(rows) + "\n" == (out / "results.md").read_text()
    assert {r["method"] for r in rows} == {"cnn", "coherence", "trees"}
    assert {r["split"] for r in rows} == {"unit"} and {r["noise_on"] for r in rows} == {
        "reference"}
    cnn = [r for r in rows if r["method"] == "cnn"]
    import h5py

    test_ids = sorted(json.loads((run / "splits.json").read_text())["test"])
    with h5py.File(schema2_dataset, "r") as f:
        truth = f["labels/kinds"][test_ids]
    assert sorted(scored) == sorted(r["snr_db"] for r in cnn)
    # Every method's per-record outputs, and the CNN's paired test against the strongest
    # other method, recomputed from them.
    saved = np.load(out / "predictions.npz")
    np.testing.assert_array_equal(np.sort(saved["unit/record"]), test_ids)
    order = np.argsort(np.argsort(saved["unit/record"]))
    np.testing.assert_array_equal(saved["unit/truth"], truth[order])  # for merge_results
    for row in cnn:
        snr = f"{row['snr_db']:g}"
        paired = row["paired"]
        rivals = [r for r in rows if r["snr_db"] == row["snr_db"] and r["method"] != "cnn"]
        assert paired["against"] == max(rivals, key=lambda r: r["exact_match"])["method"]
        mine, theirs = (np.all(saved[f"unit/{m}/{snr}/kinds"] == truth[order], axis=1)
                        for m in ("cnn", paired["against"]))
        assert mine.mean() == pytest.approx(row["exact_match"])
        assert (paired["a_only"], paired["b_only"]) == (int(np.sum(mine & ~theirs)),
                                                        int(np.sum(~mine & theirs)))
        assert 0.0 < paired["p_value"] <= 1.0
        check = row["threshold_check"]
        assert set(check["exact_match"]) == {"accuracy", "f1"} and check["best"] in ("accuracy",
                                                                                      "f1")
        assert all(0.0 <= v <= 1.0 for v in check["exact_match"].values())
        assert saved[f"unit/cnn/{snr}/scores"].shape == (len(test_ids), 6)
    for row in cnn:  # a temperature fitted on validation, the ECE before and after
        report = row["calibration"]
        p, y = np.asarray(scored[row["snr_db"]][0], float), scored[row["snr_db"]][1]
        np.testing.assert_array_equal(y, truth)  # the run's test records, and the scores
        assert row["exact_match"] == np.mean(np.all((p > row["thresholds"]) == y, axis=1))
        t = report["temperature"]
        with np.errstate(divide="ignore"):
            after = 1 / (1 + np.exp(-(np.log(p) - np.log1p(-p)) / t))
        assert t > 0 and report["ece"]["before"] == pytest.approx(_ece(p, y), abs=1e-9)
        assert report["ece"]["after"] == pytest.approx(_ece(after, y), abs=1e-6)
    assert (out / "reliability_unit_0dB.png").is_file()
    assert all(r["calibration"] is None for r in rows if r["method"] != "cnn")
    commit = bench.commit_state()
    best, split_file = (run / "checkpoints/best.pt").resolve(), (run / "splits.json").resolve()
    for row in rows:  # where each row comes from: the commit, the checkpoint, its splits
        assert row["provenance"] == {
            **commit, "splits": {str(split_file): sha256(split_file)},
            "checkpoints": {str(best): sha256(best)} if row["method"] == "cnn" else {}}

    with h5py.File(schema2_dataset, "r") as f:
        compounds = int((f["labels/kinds"][test_ids].sum(axis=1) >= 2).sum())
    for row in rows:  # the contribution error over compounds, by their interaction
        groups = row["by_interaction"]
        assert groups["superposing"]["records"] + groups["interacting"]["records"] == compounds
    assert "| split | method | SNR [dB] | contribution MAE, compounds |" in (
        out / "results.md").read_text()

    # The baselines run beside the CNN's training: its run's split, no checkpoint yet.
    (run / "checkpoints/best.pt").rename(run / "checkpoints/elsewhere.pt")
    beside = tmp_path / "beside"
    assert bench.main(["--data", str(schema2_dataset), "--out", str(beside), "--split-by",
                       "unit", "--cnn-checkpoint", str(run / "checkpoints/best.pt"),
                       "--methods", "trees", "--noise-on", "reference", "--snr", "inf",
                       "--measured", "--nperseg", "256", "--no-operating-split"]) == 0
    trees = [r for r in rows if r["method"] == "trees"]
    again = json.loads((beside / "results.json").read_text())
    assert [r["exact_match"] for r in again] == [r["exact_match"] for r in trees
                                                 if r["snr_db"] == float("inf")]

    # The orders the file draws reach the coherence baseline's signatures.
    assert bench.drawn_orders(schema2_dataset) == list(range(6, 13))


def test_noise_on_the_reference_gives_the_reference_the_same_noise_power():
    from models.base import Records

    bench = load_benchmark("diagnosis")
    rng = np.random.default_rng(0)
    signals = 10.0 + rng.standard_normal((3, 4096))
    references = 10.0 + 0.5 * rng.standard_normal((3, 4096))
    records = Records(signals, 1000.0, None, references)
    powers = bench.fluctuation_power(references)
    noisy = bench.noisy(records, 0.0, 7, [0, 1, 2], powers)
    for got, clean, power in ((noisy.signals, signals, powers),
                              (noisy.references, references, powers)):
        noise = np.var(got - clean, axis=1)
        np.testing.assert_allclose(noise, power, rtol=6 * np.sqrt(2 / 4096))
    # the two streams are independent
    a = (noisy.signals - signals).ravel()
    b = (noisy.references - references).ravel()
    assert abs(np.corrcoef(a, b)[0, 1]) < 0.05


def test_the_encoder_measures_every_record_and_reference(schema2_dataset):  # noqa: F811
    from datasets.measurement import FileEncoder
    from datasets.store import load_arrays

    bench = load_benchmark("diagnosis")
    data = load_arrays(schema2_dataset, references=True)
    true = {k: data[k].copy() for k in ("signals", "references")}
    bench.measure_through_encoder(data, schema2_dataset)
    import h5py

    with h5py.File(schema2_dataset, "r") as f:
        nominal = f["records/nominal_speed"][3]
        seed = f["records/reference_encoder_seed"][3]
    expected = FileEncoder.of_file(schema2_dataset).measure(
        true["references"][3], data["fs"], int(data["unit"][3]), float(nominal), int(seed))
    np.testing.assert_array_equal(data["references"][3], expected)
    for key in ("signals", "references"):  # measured: near the truth, never equal to it
        diff = data[key] - true[key]
        assert np.all(np.abs(diff).max(axis=1) > 0)
        assert np.abs(diff).mean() < 1e-2 * np.abs(true[key]).mean()


def test_both_splits_are_scored_at_every_snr(schema2_dataset, tmp_path,  # noqa: F811
                                             monkeypatch):
    bench = load_benchmark("diagnosis")
    scored = []

    def spy(data, train, test, args, snrs, label, *more, **kw):
        scored.append((label, list(snrs)))
    monkeypatch.setattr(bench, "run_split", spy)
    assert bench.main(["--data", str(schema2_dataset), "--out", str(tmp_path), "--split-by",
                       "unit", "--methods", "trees", "--snr", "inf", "10", "0"]) == 0
    assert scored == [("unit", [float("inf"), 10.0, 0.0]),
                      ("operating", [float("inf"), 10.0, 0.0])]
    scored.clear()
    assert bench.main(["--data", str(schema2_dataset), "--out", str(tmp_path), "--split-by",
                       "unit", "--methods", "trees", "--snr", "inf", "--operating-split-only"]
                      ) == 0
    assert scored == [("operating", [float("inf")])]


def _self_referencing_copy(schema2_dataset, tmp_path):  # noqa: F811
    """The file with one healthy record's reference made the record itself, as an ideal
    model's would be (its healthy record and its reference the same run)."""
    import shutil

    import h5py

    copy = tmp_path / "self.h5"
    shutil.copy(schema2_dataset, copy)
    with h5py.File(copy, "r+") as f:
        healthy = int(np.flatnonzero(f["labels/class_id"][:] == 0)[0])
        f["references"][healthy] = f["signals"][healthy]
        return copy, int(f["records/index"][healthy])


def test_the_benchmark_refuses_a_file_whose_healthy_records_are_their_own_references(
        schema2_dataset, tmp_path, capsys):  # noqa: F811
    """Issue 38's guard, in both commands: exit 2 (train: a ConfigError) with one line
    naming the file and the record, before any fit."""
    from datasets.splits import refuse_self_referencing_file

    refuse_self_referencing_file(schema2_dataset)  # its own: independent references
    copy, record = _self_referencing_copy(schema2_dataset, tmp_path)
    bench = load_benchmark("diagnosis")
    assert bench.main(["--data", str(copy), "--out", str(tmp_path / "out"), "--split-by",
                       "unit", "--noise-on", "reference"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"({record})" in err[0] and "self.h5" in err[0]
    assert not (tmp_path / "out").exists()
    with pytest.raises(train.ConfigError,
                       match=rf"data.healthy_reference = stored: .*\({record}\)"):
        train.build_data(compose_train(copy, "data.split.by=unit", "data.length=512",
                                       "+data.record_spectrum={nfft:2048,bins:128}",
                                       "data.healthy_reference=stored"))


def _resume_argv(data, out, *more):
    """A run of the trees, as tests/models/test_diagnosis_resume.py stops and resumes it."""
    return ["--data", str(data), "--out", str(out), "--split-by", "unit", "--methods",
            "trees", "spectrum_trees", "--snr", "inf", "0", "--noise-on", "reference",
            "--no-operating-split", "--fractions", "0.5", "0.25", "0.25",
            "--baselines-fit-on", "train", "--trees-tune", "0", *more]


def test_resume_refuses_another_runs_options_or_nothing_to_resume(
        schema2_dataset, tmp_path, capsys, monkeypatch):  # noqa: F811
    bench = load_benchmark("diagnosis")
    out = tmp_path / "out"
    assert bench.main(_resume_argv(schema2_dataset, out, "--resume")) == 2
    assert "holds no args.json" in capsys.readouterr().err
    monkeypatch.setattr(bench, "run_split", lambda *args, **kwargs: None)
    assert bench.main(_resume_argv(schema2_dataset, out)) == 0  # its options, and no row
    saved = json.loads((out / "args.json").read_text())
    assert saved["snr"] == [float("inf"), 0.0] and "resume" not in saved
    (out / "args.json").write_text(json.dumps({**saved, "snr": [1.0]}))
    capsys.readouterr()
    assert bench.main(_resume_argv(schema2_dataset, out, "--resume")) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--snr [1.0] there, [inf, 0.0] here" in err
