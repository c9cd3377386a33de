"""benchmarks/diagnosis.py with the trees at their strongest (the schema-2.1 benchmark's
settings): waviness orders, slip, scalars, hyperparameters tuned on validation, and the
threshold criterion confirmed on each baseline's own validation scores."""

import json

import numpy as np
import pytest

from tests.conftest import load_benchmark
from tests.test_train import schema2_dataset  # noqa: F401 - a fixture

STRONG = ["--trees-orders", "dataset", "--trees-slip", "0.02", "--trees-scalars"]


def test_the_strong_trees_are_tuned_on_validation_and_score_as_a_plain_fit(
        schema2_dataset, tmp_path):  # noqa: F811
    from datasets.splits import split_records
    from datasets.store import load_arrays
    from models.base import Records
    from models.classical.trees import DEFAULT_GRID, TreeDiagnoser
    from models.metrics import evaluate

    bench = load_benchmark("diagnosis")
    out = tmp_path / "bench"
    assert bench.main(["--data", str(schema2_dataset), "--out", str(out), "--split-by", "unit",
                       "--methods", "trees", "spectrum_trees", "coherence", "--nperseg", "256",
                       *STRONG,
                       "--trees-tune", "inf",
                       "--baselines-fit-on", "train", "--baselines-threshold-check",
                       "--fractions", "0.5", "0.25", "0.25", "--threshold", "accuracy",
                       "--noise-on", "reference", "--snr", "inf", "0",
                       "--no-operating-split"]) == 0
    rows = json.loads((out / "results.json").read_text())
    trees = [r for r in rows if r["method"] == "trees"]
    assert len(trees) == 2 and all(r["tuning"] == trees[0]["tuning"] for r in trees)
    tuning = trees[0]["tuning"]
    assert len(tuning["candidates"]) == np.prod([len(v) for v in DEFAULT_GRID.values()])
    best = max(c["exact_match"] for c in tuning["candidates"])
    assert tuning["chosen"] == next(c["params"] for c in tuning["candidates"]
                                    if c["exact_match"] == best)
    for row in rows:  # every baseline's criterion confirmed on its validation scores
        check = row["threshold_check"]
        assert set(check["exact_match"]) == {"accuracy", "f1"}
        assert check["best"] == max(("accuracy", "f1"),
                                    key=lambda c: (check["exact_match"][c], c == "accuracy"))
    assert all(r["tuning"] is None for r in rows if r["method"] == "coherence")
    spectrum = [r for r in rows if r["method"] == "spectrum_trees"]
    assert len(spectrum) == 2 and spectrum[0]["tuning"]["chosen"] in [
        c["params"] for c in spectrum[0]["tuning"]["candidates"]]
    # The clean row is a plain fit with these settings and the chosen hyperparameters.
    data = load_arrays(schema2_dataset, references=True)
    split = split_records(schema2_dataset, (0.5, 0.25, 0.25), seed=0, by="unit")
    assert tuning["n_fit"] == len(split["train"]) and tuning["n_validation"] == len(split["val"])
    plain = TreeDiagnoser(data["base_case"], threshold="accuracy", slip=0.02,
                          orders=range(6, 13), scalars=True, random_state=0,
                          **tuning["chosen"])
    plain.fit(Records.from_arrays(data, split["train"]),
              {"kinds": data["kinds"][split["train"]],
               "contributions": data["contributions"][split["train"]]})
    scores = evaluate(plain.predict(Records.from_arrays(data, split["test"])),
                      data["kinds"][split["test"]])
    clean = next(r for r in trees if r["snr_db"] == float("inf"))
    assert clean["exact_match"] == scores["exact_match"]


@pytest.mark.parametrize("flags", [["--trees-tune", "0"], ["--baselines-threshold-check"],
                                   ["--trees-slip", "0.6"]])
def test_the_strong_settings_refuse_what_they_cannot_do(schema2_dataset, tmp_path,  # noqa: F811
                                                      capsys, flags):
    """Tuning or checking on validation records the baselines are fitted on is refused, as
    is a slip out of range: exit 2 with the flag named, before any work."""
    bench = load_benchmark("diagnosis")
    with pytest.raises(SystemExit) as stop:
        bench.main(["--data", str(schema2_dataset), "--out", str(tmp_path / "out"),
                    "--methods", "trees", *flags])
    assert stop.value.code == 2 and flags[0] in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_bad_folds_are_refused_before_any_output(schema2_dataset, tmp_path,  # noqa: F811
                                                capsys):
    """A fold the file cannot make is one line and exit 2, before the records are read and
    before the output folder exists."""
    bench = load_benchmark("diagnosis")
    out = tmp_path / "out"
    assert bench.main(["--data", str(schema2_dataset), "--out", str(out), "--split-by", "unit",
                       "--methods", "trees", "--folds", "5", "--fold", "7"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("diagnosis: error: --folds") and not out.exists()
