"""benchmarks/seed_spread.py: a benchmark's rows over seeds, as mean and half-range."""

import json
import math

import pytest

from tests.conftest import load_benchmark

KINDS = ("distributed_inner", "distributed_outer", "distributed_ball", "localized_inner",
         "localized_outer", "localized_ball")


def row(method, snr, exact, auroc, ece=None, mae=0.1):
    return {"split": "unit", "method": method, "snr_db": snr, "noise_on": "reference",
            "exact_match": exact, "macro_f1": exact, "contribution_mae": mae,
            "contribution_mae_compound": 2 * mae, "seconds_per_record": 0.002, "n_test": 10,
            "per_kind": {k: {"auroc": auroc} for k in KINDS},
            "calibration": None if ece is None else {"ece": {"before": 0.2, "after": ece}}}


def test_rows_join_over_seeds_as_mean_and_half_range(tmp_path):
    spread = load_benchmark("seed_spread")
    runs = [[row("cnn", math.inf, 0.90, 0.99, ece=0.03), row("trees", 0.0, 0.50, 0.80)],
            [row("cnn", math.inf, 0.94, 0.97, ece=0.05), row("trees", 0.0, 0.40, 0.90)]]
    rows = spread.spread_rows(runs)
    cnn, trees = rows
    assert cnn["exact_match"] == {"mean": pytest.approx(0.92), "spread": pytest.approx(0.02),
                                  "values": [0.90, 0.94]}
    assert cnn["mean_auroc"]["mean"] == pytest.approx(0.98)
    assert cnn["ece_after"]["mean"] == pytest.approx(0.04)
    assert math.isnan(trees["ece_after"]["mean"])
    assert trees["exact_match"]["spread"] == pytest.approx(0.05)
    operating = dict(row("cnn", math.inf, 0.6, 0.9), split="operating")  # one seed only
    one = spread.spread_rows([runs[0] + [operating], runs[1]])[-1]
    assert one["seeds"] == 1 and spread.cell(one["exact_match"]) == "0.600"
    for k, rows_k in enumerate([runs[0] + [operating], runs[1]]):
        for r in rows_k:
            r["provenance"] = {"commit": f"{k}" * 40, "checkpoints": {f"s{k}.pt": "ab"}}
        (tmp_path / f"s{k}.json").write_text(json.dumps(rows_k))
    out = tmp_path / "out"
    assert spread.main([str(tmp_path / "s0.json"), str(tmp_path / "s1.json"),
                        "--out", str(out)]) == 0
    saved = json.loads((out / "results.json").read_text())
    here = load_benchmark("diagnosis").commit_state()
    for r in saved:  # the commit it was joined at, and each seed's row's own provenance
        held = [0, 1] if r["seeds"] == 2 else [0]
        assert r["provenance"] == {**here, "seeds": [
            {"commit": f"{k}" * 40, "checkpoints": {f"s{k}.pt": "ab"}} for k in held]}
    assert spread.table(saved) + "\n" == (out / "results.md").read_text()  # byte for byte
    assert "| unit | cnn | clean | 0.920 ± 0.020 |" in (out / "results.md").read_text()
    assert "| operating | cnn | clean | 0.600 |" in (out / "results.md").read_text()
    from matplotlib.image import imread
    height, width = imread(out / "accuracy_vs_snr.png").shape[:2]
    assert width > 1.3 * 6.5 * 120 > height  # two panels side by side, one per split


def test_runs_that_are_not_one_benchmark_are_refused(tmp_path, capsys):
    spread = load_benchmark("seed_spread")
    with pytest.raises(ValueError, match="1 run"):
        spread.spread_rows([[row("cnn", 0.0, 0.9, 0.9)]])
    with pytest.raises(ValueError, match="run 1 shares no row"):
        spread.spread_rows([[row("cnn", 0.0, 0.9, 0.9)], [row("trees", 0.0, 0.9, 0.9)]])
    other = row("cnn", 0.0, 0.9, 0.9)
    other["noise_on"] = "record"
    with pytest.raises(ValueError, match="set the noise on"):
        spread.spread_rows([[row("cnn", 0.0, 0.9, 0.9)], [other]])
    (tmp_path / "a.json").write_text(json.dumps([row("cnn", 0.0, 0.9, 0.9)]))
    out = tmp_path / "out"
    assert spread.main([str(tmp_path / "a.json"), str(tmp_path / "missing.json"),
                        "--out", str(out)]) == 2
    assert "seed_spread: error:" in capsys.readouterr().err and not out.exists()


def folds(tmp_path, ids, operating=True):
    """One run per fold in ``tmp_path/fK/`` (results.json, predictions.npz holding
    ``ids[K]`` as its test records of the split by unit); fold 0 also holds the split by
    operating condition."""
    import numpy as np

    exact = (0.90, 0.80, 0.95, 0.86, 0.70)
    paths = []
    for k, test in enumerate(ids):
        rows = [row("cnn", math.inf, exact[k], 0.99, ece=0.03 + 0.01 * k),
                row("trees", 0.0, exact[k] / 2, 0.80)]
        saved = {"unit/record": np.asarray(test)}
        if k == 0 and operating:
            rows.append(dict(row("cnn", math.inf, 0.6, 0.9), split="operating"))
            saved["operating/record"] = np.arange(100, 110)  # shared by no other run
        for r in rows:
            r["provenance"] = {"commit": f"{k}" * 40, "checkpoints": {}}
        (tmp_path / f"f{k}").mkdir()
        (tmp_path / f"f{k}" / "results.json").write_text(json.dumps(rows))
        np.savez_compressed(tmp_path / f"f{k}" / "predictions.npz", **saved)
        paths.append(str(tmp_path / f"f{k}" / "results.json"))
    return paths


def test_folds_join_as_mean_and_standard_deviation(tmp_path):
    import numpy as np

    spread = load_benchmark("seed_spread")
    paths = folds(tmp_path, [np.arange(10 * k, 10 * k + 10) for k in range(5)])
    runs = [json.loads(open(p).read()) for p in paths]
    cnn, trees, operating = spread.spread_rows(runs, "folds")
    values = [0.90, 0.80, 0.95, 0.86, 0.70]
    assert cnn["exact_match"] == {"mean": pytest.approx(np.mean(values)),
                                  "spread": pytest.approx(np.std(values, ddof=1)),
                                  "values": values}
    assert trees["exact_match"]["spread"] == pytest.approx(np.std(values, ddof=1) / 2)
    assert cnn["ece_after"]["spread"] == pytest.approx(np.std([0.03, 0.04, 0.05, 0.06, 0.07],
                                                              ddof=1))
    assert (cnn["over"], cnn["runs"], operating["runs"]) == ("folds", 5, 1)
    assert "seeds" not in cnn and spread.cell(operating["exact_match"]) == "0.600"
    out = tmp_path / "out"
    assert spread.main([*paths, "--over", "folds", "--out", str(out)]) == 0
    saved = json.loads((out / "results.json").read_text())
    assert [len(r["provenance"]["runs"]) for r in saved] == [5, 5, 1]
    text = (out / "results.md").read_text()
    assert spread.table(saved) + "\n" == text  # byte for byte from its JSON
    assert (f"| unit | cnn | clean | {np.mean(values):.3f} ± "
            f"{np.std(values, ddof=1):.3f} |") in text
    assert "Mean ± standard deviation over 5 folds (disjoint test units)" in text
    assert "half-range" not in text and "seeds" not in text
    assert (out / "accuracy_vs_snr.png").is_file()


def test_folds_whose_test_records_overlap_or_lack_predictions_are_refused(tmp_path, capsys):
    import numpy as np

    spread = load_benchmark("seed_spread")
    shared = [np.arange(10), np.arange(5, 15), np.arange(20, 30)]  # folds 0 and 1: 5-9
    paths = folds(tmp_path, shared)
    out = tmp_path / "out"
    assert spread.main([*paths, "--over", "folds", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "share 5 test records of the split by unit" in err
    assert str(tmp_path / "f0" / "predictions.npz") in err
    assert str(tmp_path / "f1" / "predictions.npz") in err and not out.exists()
    assert spread.main([*paths, "--out", str(out)]) == 0  # seeds read no predictions
    (tmp_path / "f2" / "predictions.npz").unlink()
    out = tmp_path / "out2"
    assert spread.main([paths[0], paths[2], "--over", "folds", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{tmp_path / 'f2' / 'predictions.npz'}: missing" in err
    assert not out.exists()
    np.savez_compressed(tmp_path / "f2" / "predictions.npz", **{"unit/record": np.arange(3)})
    assert spread.main([paths[0], paths[2], "--over", "folds", "--out", str(out)]) == 2
    assert "unit/record 3, its run's rows test [10] records" in capsys.readouterr().err
