"""benchmarks/diagnosis.py --resume: a run stopped midway goes on to the rows an
uninterrupted run gives, scoring only those it lacked (slow; its refusals are in
tests/models/test_benchmark_schema2.py, on that module's file)."""

import json

import numpy as np
import pytest

from tests.conftest import load_benchmark
from tests.test_train import schema2_dataset  # noqa: F401 - a fixture


def _argv(data, out, *more):
    return ["--data", str(data), "--out", str(out), "--split-by", "unit", "--methods",
            "trees", "spectrum_trees", "--snr", "inf", "0", "--noise-on", "reference",
            "--no-operating-split", "--fractions", "0.5", "0.25", "0.25",
            "--baselines-fit-on", "train", "--trees-tune", "0", *more]


@pytest.mark.slow  # two runs of the trees, tuned (about 70 s)
def test_a_stopped_run_resumes_to_the_rows_of_an_uninterrupted_one(
        schema2_dataset, tmp_path, capsys, monkeypatch):  # noqa: F811
    bench = load_benchmark("diagnosis")
    whole = tmp_path / "whole"
    assert bench.main(_argv(schema2_dataset, whole)) == 0
    expected = json.loads((whole / "results.json").read_text())
    assert [(r["method"], r["snr_db"]) for r in expected] == [
        ("trees", float("inf")), ("trees", 0.0), ("spectrum_trees", float("inf")),
        ("spectrum_trees", 0.0)]
    # the same run, stopped after its third row
    stopped = tmp_path / "stopped"
    calls = []
    save = bench.save_predictions

    def stop_after_three(path, predictions):
        save(path, predictions)
        calls.append(path)
        if len(calls) == 3:
            raise KeyboardInterrupt
    monkeypatch.setattr(bench, "save_predictions", stop_after_three)
    with pytest.raises(KeyboardInterrupt):
        bench.main(_argv(schema2_dataset, stopped))
    monkeypatch.setattr(bench, "save_predictions", save)
    assert len(json.loads((stopped / "results.json").read_text())) == 3
    scored, tuned = [], []
    evaluate, tune_trees = bench.evaluate, bench.tune_trees
    monkeypatch.setattr(bench, "tune_trees", lambda *a, **k: tuned.append(a[0]) or
                        tune_trees(*a, **k))

    def counting(*args, **kwargs):
        scored.append(1)
        return evaluate(*args, **kwargs)
    monkeypatch.setattr(bench, "evaluate", counting)
    capsys.readouterr()
    assert bench.main(_argv(schema2_dataset, stopped, "--resume")) == 0
    assert len(scored) == 1  # only the row it lacked
    assert tuned == []  # spectrum_trees' choice kept from its first row, not made again
    assert "3 rows kept" in capsys.readouterr().out
    resumed = json.loads((stopped / "results.json").read_text())
    for a, b in zip(resumed, expected, strict=True):
        a.pop("provenance"), b.pop("provenance")
        a.pop("seconds_per_record"), b.pop("seconds_per_record")
        a.get("tuning") and a["tuning"].pop("seconds", None)
        assert a == b
    with np.load(stopped / "predictions.npz") as one, np.load(whole / "predictions.npz") as two:
        assert sorted(one) == sorted(two)
        for key in one:
            np.testing.assert_array_equal(one[key], two[key])
