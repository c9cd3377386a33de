"""benchmarks/encoder_axis.py: the schema-2.1 benchmark's encoder axis, end to end on a
tiny schema-2 file (fewer values than the definition's), against a plain fit and score
through the file's own encoder; its points; its one-line refusals."""

import json
import math

import numpy as np
import pytest

from tests.conftest import load_benchmark
from tests.test_train import schema2_dataset  # noqa: F401 - a fixture


def test_the_axis_has_the_definitions_points_the_files_encoder_once_per_factor():
    from sim.encoder import Encoder

    axis = load_benchmark("encoder_axis")
    typical = Encoder.typical()
    points = axis.points(typical, list(axis.FACTORS))
    assert [(p.factor, p.value) for p in points] == [
        ("lines", 256), ("lines", 1024), ("lines", 2048), ("lines", 8192),
        ("clock", 10), ("clock", 50), ("clock", 100), ("jitter", 5), ("jitter", 50),
        ("jitter", 500), ("line_errors", 0), ("line_errors", 1), ("line_errors", 10)]
    assert len({p.encoder for p in points}) == 10  # the default measured once
    assert [p for p in points if p.default] == [p for p in points if p.encoder == typical]
    assert [p.factor for p in points if p.default] == list(axis.FACTORS)
    by = {(p.factor, p.value): p.encoder for p in points}
    assert by["jitter", 500] == Encoder.typical(jitter_rms=500e-9)
    assert by["line_errors", 10].line_error_rms_deg == pytest.approx(1.4e-3)
    assert by["clock", 10].clock_hz == 10e6
    # Another file's encoder: its own value joins the factor's.
    other = [p for p in axis.points(Encoder.typical(lines=4096), ["lines"]) if p.default]
    assert [(p.value, p.encoder.lines) for p in other] == [(4096, 4096)]


def test_the_encoder_axis_end_to_end(schema2_dataset, tmp_path, capsys):  # noqa: F811
    from datasets.features import vibration_power
    from datasets.measurement import measure_file
    from datasets.noise_floor import noise_cut_hz
    from datasets.splits import split_records
    from datasets.store import load_arrays
    from models.base import Records
    from models.classical.trees import TreeDiagnoser
    from models.metrics import evaluate

    axis = load_benchmark("encoder_axis")
    out = tmp_path / "axis"
    assert axis.main(["--data", str(schema2_dataset), "--out", str(out), "--folds", "3",
                      "--fold", "0", "--methods", "trees", "--factors", "lines", "jitter",
                      "--lines", "256", "1024", "2048", "--jitter-ns", "5", "500"]) == 0
    rows = json.loads((out / "results.json").read_text())
    assert [(r["factor"], r["value"], r["method"]) for r in rows] == [
        ("lines", 256, "trees"), ("lines", 1024, "trees"), ("lines", 2048, "trees"),
        ("jitter", 5, "trees"), ("jitter", 500, "trees")]
    defaults = [r for r in rows if r["default"]]
    assert [(r["factor"], r["value"]) for r in defaults] == [("lines", 2048), ("jitter", 5)]
    keys = ("exact_match", "macro_f1", "encoder_noise_rms_rad_s", "encoder_snr_db")
    assert [defaults[0][k] for k in keys] == [defaults[1][k] for k in keys]  # computed once
    assert "lines 2048: " in capsys.readouterr().out

    # The default point is a plain fit and score through the file's own encoder.
    data = load_arrays(schema2_dataset, references=True)
    true_references = data["references"].copy()
    measure_file(data, schema2_dataset, cache=False)
    split = split_records(schema2_dataset, (0.7, 0.15, 0.15), seed=0, by="unit", folds=3,
                          fold=0)
    train, test = split["train"], split["test"]
    trees = TreeDiagnoser(data["base_case"], threshold="accuracy", reference=True,
                          random_state=0)
    trees.fit(Records.from_arrays(data, train), {"kinds": data["kinds"][train],
                                                 "contributions": data["contributions"][train]})
    scores = evaluate(trees.predict(Records.from_arrays(data, test)), data["kinds"][test],
                      data["contributions"][test])
    assert defaults[0]["exact_match"] == scores["exact_match"]
    assert defaults[0]["macro_f1"] == scores["macro_f1"]
    assert {r["n_test"] for r in rows} == {len(test)}
    # Its noise: the measured less the true test references above the cut, median.
    cut = noise_cut_hz(schema2_dataset)
    noise = vibration_power(data["references"][test] - true_references[test], data["fs"], cut)
    assert defaults[0]["encoder_noise_rms_rad_s"] == pytest.approx(np.median(np.sqrt(noise)))
    snr = 10 * np.log10(vibration_power(true_references[test], data["fs"], cut) / noise)
    assert defaults[0]["encoder_snr_db"] == pytest.approx(np.median(snr))

    # Physics: jitter adds noise. Fewer lines give less noise above the cut here, not
    # more: each line interval's errors (the line errors, which dominate the typical
    # encoder, the quantisation and the jitter) scale as lines / the interval, and with
    # fewer lines the estimates span a narrower band (orders up to lines / 2), so less of
    # that noise falls above the cut (experiments/encoder_noise_level.py: -8.5 dB at 256
    # lines, -23.6 dB at 2048).
    level = {(r["factor"], r["value"]): r["encoder_noise_rms_rad_s"] for r in rows}
    assert level["jitter", 500] > 2 * level["jitter", 5]
    assert level["lines", 256] < level["lines", 1024] < level["lines", 2048]
    assert all(math.isfinite(r["encoder_snr_db"]) for r in rows)

    assert (out / "encoder_axis.png").stat().st_size > 10_000
    text = (out / "results.md").read_text()
    assert text == axis.table(rows) + "\n" and "| lines | 2048 (default) | trees |" in text
    commit = load_benchmark("diagnosis").commit_state()
    assert all(r["provenance"] == {**commit, "checkpoints": {}, "splits": {}} for r in rows)


@pytest.mark.parametrize("argv, says", [
    (["--folds", "3", "--fold", "3"], "--fold 3"),
    (["--methods", "spectra"], "--methods"),
    (["--methods", "cnn"], "--cnn-checkpoint"),
    (["--lines", "0"], "encoder.lines"),
])
def test_bad_input_is_one_line_and_exit_2_before_any_work(schema2_dataset, tmp_path,  # noqa: F811
                                                          capsys, argv, says):
    axis = load_benchmark("encoder_axis")
    out = tmp_path / "out"
    assert axis.main(["--data", str(schema2_dataset), "--out", str(out), *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("encoder_axis: error:") and says in err[0]
    assert not out.exists()


def test_a_missing_file_is_one_line_and_exit_2(tmp_path, capsys):
    axis = load_benchmark("encoder_axis")
    assert axis.main(["--data", str(tmp_path / "missing.h5"), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "missing.h5" in err[0]


def test_the_baselines_read_as_diagnosis_py_s_options_say(schema2_dataset, tmp_path,  # noqa: F811
                                                          monkeypatch):
    """The trees' strong settings and their tuning reach every encoder's fit: the options
    are diagnosis.py's own (benchmarks/support/methods.add_baseline_arguments), and with
    --trees-tune the fold's validation records go to run_split."""
    axis = load_benchmark("encoder_axis")
    calls = []

    def spy(data, train, test, args, snrs, label, checkpoints=(), val=None, **_):
        calls.append((args, val, data["trees_orders"]))
        return []
    monkeypatch.setattr(axis, "run_split", spy)
    assert axis.main(["--data", str(schema2_dataset), "--out", str(tmp_path / "out"),
                      "--folds", "3", "--factors", "lines", "--lines", "1024",
                      "--trees-orders", "dataset", "--trees-slip", "0.02", "--trees-scalars",
                      "--trees-tune", "inf"]) == 0
    assert len(calls) == 2  # the file's encoder and 1024 lines
    for args, val, orders in calls:
        assert (args.trees_slip, args.trees_scalars, args.trees_tune) == (0.02, True, np.inf)
        assert args.baselines_fit_on == "train" and val is not None and len(val)
        assert list(orders) == list(range(6, 13))


@pytest.mark.slow  # ~20 s: trains a CNN for the axis to score
def test_the_encoder_axis_scores_a_checkpoint_s_cnn(schema2_dataset, tmp_path):  # noqa: F811
    """The CNN on the axis: a checkpoint trained on the fold's split, scored on each
    encoder's measured IAS by its own thresholds (no joint decision, as in the run)."""
    import train
    from tests.test_train import compose_train

    cfg = compose_train(schema2_dataset, "data.split.by=unit", "data.split.folds=3",
                        "data.split.fold=0", "data.measured=true", "model=wdcnn_small",
                        "data.length=512", "trainer.max_epochs=1", "trainer.patience=null")
    train.train(cfg, tmp_path / "run")
    axis = load_benchmark("encoder_axis")
    out = tmp_path / "axis"
    assert axis.main(["--data", str(schema2_dataset), "--out", str(out), "--folds", "3",
                      "--fold", "0", "--fractions", "0.7", "0.15", "0.15", "--methods", "cnn",
                      "--cnn-checkpoint", str(tmp_path / "run" / "checkpoints" / "best.pt"),
                      "--factors", "lines", "--lines", "256", "2048"]) == 0
    rows = json.loads((out / "results.json").read_text())
    assert [(r["value"], r["method"]) for r in rows] == [(256, "cnn"), (2048, "cnn")]
    assert all(0.0 <= r["exact_match"] <= 1.0 for r in rows)
