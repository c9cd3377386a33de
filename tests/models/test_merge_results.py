"""benchmarks/merge_results.py joins the rows of runs on one test split, and only those."""

import json
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import load_benchmark


def _row(method, snr, n_test=1500, split="record", noise_on="record", exact=0.5):
    return {"split": split, "method": method, "snr_db": snr, "noise_on": noise_on,
            "exact_match": exact, "macro_f1": 0.6, "contribution_mae": 0.1,
            "seconds_per_record": 1e-3, "n_test": n_test, "scored_on": "test"}


def _write(path, rows):
    for r in rows:  # the run's provenance, as benchmarks/diagnosis.py writes it
        r.setdefault("provenance", {"commit": path.stem * 40, "checkpoints": {}, "splits": {}})
    path.write_text(json.dumps(rows))
    return str(path)


def test_the_named_methods_of_each_file_make_one_table_and_figure(tmp_path):
    merge = load_benchmark("merge_results")
    cnn_run = _write(tmp_path / "a.json", [_row("cnn", 0.0, exact=0.8),
                                           _row("coherence", 0.0, exact=0.2)])
    baselines = _write(tmp_path / "b.json", [_row("coherence", 0.0, exact=0.3),
                                             _row("envelope", 0.0, exact=0.1)])
    out = tmp_path / "merged"
    assert merge.main([f"{cnn_run}:cnn", baselines, "--out", str(out)]) == 0
    rows = json.loads((out / "results.json").read_text())
    assert [(r["method"], r["exact_match"]) for r in rows] == [
        ("cnn", 0.8), ("coherence", 0.3), ("envelope", 0.1)]
    # each row keeps the provenance of the run it comes from
    assert [r["provenance"]["commit"] for r in rows] == ["a" * 40, "b" * 40, "b" * 40]
    assert "| record | coherence | 0 | 0.300 |" in (out / "results.md").read_text()
    assert (out / "accuracy_vs_snr.png").stat().st_size > 0


@pytest.mark.parametrize("second, message", [
    ([_row("cnn", 0.0)], "given twice"),
    ([_row("envelope", 0.0, n_test=750)], "scored on"),
    ([_row("envelope", 0.0, noise_on="healthy")], "one noise definition"),
])
def test_rows_of_another_split_or_given_twice_are_refused_before_writing(
        tmp_path, capsys, second, message):
    merge = load_benchmark("merge_results")
    first = _write(tmp_path / "a.json", [_row("cnn", 0.0)])
    other = _write(tmp_path / "b.json", second)
    with pytest.raises(SystemExit):
        merge.main([first, other, "--out", str(tmp_path / "merged")])
    assert message in capsys.readouterr().err
    assert not (tmp_path / "merged").exists()


def test_a_method_the_file_lacks_or_a_missing_file_is_refused(tmp_path, capsys):
    merge = load_benchmark("merge_results")
    first = _write(tmp_path / "a.json", [_row("cnn", 0.0)])
    for argv, message in (([f"{first}:envelope"], "no rows of ['envelope']"),
                          ([str(tmp_path / "none.json")], "no such file")):
        with pytest.raises(SystemExit):
            merge.main([*argv, "--out", str(tmp_path / "merged")])
        assert message in capsys.readouterr().err


def _predictions(path, split, methods, records, truth, decided):
    """``predictions.npz`` beside ``path`` as diagnosis.py writes it: ``decided`` maps a
    method to its (n, 6) decisions at SNR 0."""
    saved = {f"{split}/record": np.asarray(records), f"{split}/truth": np.asarray(truth, bool)}
    for method in methods:
        saved[f"{split}/{method}/0/kinds"] = np.asarray(decided[method], bool)
        saved[f"{split}/{method}/0/scores"] = np.asarray(decided[method], np.float32)
    np.savez_compressed(path.with_name("predictions.npz"), **saved)


def test_runs_apart_are_paired_record_by_record_against_the_strongest(tmp_path):
    merge = load_benchmark("merge_results")
    (tmp_path / "a").mkdir(), (tmp_path / "b").mkdir()
    truth = np.zeros((10, 6), bool)
    truth[:, 0] = True
    cnn = truth.copy()
    cnn[:2, 0] = False                  # the CNN misses records 0, 1
    envelope = truth.copy()
    envelope[2:9, 0] = False            # the envelope misses 2-8 (right on 0, 1, 9)
    coherence = ~truth                  # never right
    decided = {"cnn": cnn, "envelope": envelope, "coherence": coherence}
    a = _write(tmp_path / "a" / "results.json",
               [{**_row("cnn", 0.0, n_test=10, exact=0.8), "paired": {"stale": True}}])
    b = _write(tmp_path / "b" / "results.json",
               [_row("envelope", 0.0, n_test=10, exact=0.3),
                _row("coherence", 0.0, n_test=10, exact=0.0)])
    _predictions(Path(a), "record", ["cnn"], np.arange(10), truth, decided)
    _predictions(Path(b), "record", ["envelope", "coherence"], np.arange(10), truth, decided)
    out = tmp_path / "merged"
    assert merge.main([a, b, "--out", str(out)]) == 0
    cnn_row = json.loads((out / "results.json").read_text())[0]
    # discordant: CNN alone right on 2-8 (7), the envelope alone on 0, 1 (2)
    assert cnn_row["paired"] == {"against": "envelope", "test": "McNemar, exact",
                                 "a_only": 7, "b_only": 2,
                                 "p_value": pytest.approx(0.1796875)}
    with np.load(out / "predictions.npz") as saved:
        assert sorted(saved) == sorted(["record/record", "record/truth"] + [
            f"record/{m}/0/{k}" for m in decided for k in ("kinds", "scores")])
        assert np.array_equal(saved["record/envelope/0/kinds"], envelope)
    # another test split's records: refused before anything is written
    _predictions(Path(b), "record", ["envelope", "coherence"], np.arange(1, 11), truth,
                 decided)
    with pytest.raises(SystemExit):
        merge.main([a, b, "--out", str(tmp_path / "refused")])
    assert not (tmp_path / "refused").exists()


def test_two_recipes_of_the_cnn_sit_side_by_side_each_paired_against_a_baseline(tmp_path):
    """``FILE:cnn=cnn_reference`` renames a run's CNN rows and their decisions; the
    renamed row is a CNN's, paired against the strongest baseline, not against the
    other CNN."""
    merge = load_benchmark("merge_results")
    for d in "abc":
        (tmp_path / d).mkdir()
    truth = np.zeros((10, 6), bool)
    truth[:, 0] = True
    cnn, reference, envelope = truth.copy(), truth.copy(), truth.copy()
    reference[:1, 0] = False            # the reference recipe misses record 0 alone
    envelope[:6, 0] = False             # the envelope misses 0-5
    runs = {"a": ("cnn", cnn, 1.0), "b": ("cnn", reference, 0.9),
            "c": ("envelope", envelope, 0.4)}
    paths = {}
    for d, (method, decided, exact) in runs.items():
        paths[d] = _write(tmp_path / d / "results.json",
                          [_row(method, 0.0, n_test=10, exact=exact)])
        _predictions(Path(paths[d]), "record", [method], np.arange(10), truth,
                     {method: decided})
    out = tmp_path / "merged"
    assert merge.main([paths["a"], f"{paths['b']}:cnn=cnn_reference", paths["c"],
                       "--out", str(out)]) == 0
    rows = {r["method"]: r for r in json.loads((out / "results.json").read_text())}
    assert list(rows) == ["cnn", "cnn_reference", "envelope"]
    assert rows["cnn"]["paired"]["against"] == "envelope"
    assert (rows["cnn"]["paired"]["a_only"], rows["cnn"]["paired"]["b_only"]) == (6, 0)
    assert rows["cnn_reference"]["paired"]["against"] == "envelope"
    assert (rows["cnn_reference"]["paired"]["a_only"],
            rows["cnn_reference"]["paired"]["b_only"]) == (5, 0)
    with np.load(out / "predictions.npz") as saved:
        assert np.array_equal(saved["record/cnn_reference/0/kinds"], reference)
        assert np.array_equal(saved["record/cnn/0/kinds"], cnn)
    # the same name given to two files' rows: refused
    with pytest.raises(SystemExit):
        merge.main([paths["a"], f"{paths['b']}:cnn", "--out", str(tmp_path / "twice")])
