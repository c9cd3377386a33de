"""benchmarks/merge_results.py joins the rows of runs on one test split, and only those."""

import json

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
