"""benchmarks/readme_table.py: the README's table from the folds of the run of record."""

import math

import pytest

from tests.conftest import load_benchmark


def _row(split, method, snr, exact, mae=0.1, seconds=0.02):
    kinds = {k: {"auroc": 0.9} for k in "abcdef"}
    return {"split": split, "method": method, "snr_db": snr, "noise_on": "vibration",
            "exact_match": exact, "macro_f1": 0.5, "contribution_mae": mae,
            "seconds_per_record": seconds, "n_test": 10, "per_kind": kinds,
            "provenance": {}}


def _folds():
    runs = []
    for k, shift in enumerate((0.0, 0.02)):
        rows = []
        for method, base in (("cnn", 0.7), ("cnn_reference", 0.6), ("trees", 0.5)):
            rows += [_row("unit", method, s, base + shift - d, mae=0.1 - base / 10)
                     for s, d in ((math.inf, 0.0), (0.0, 0.1))]
        if k == 0:  # the split by operating condition: one run holds it
            rows += [_row("operating", m, math.inf, e)
                     for m, e in (("cnn", 0.55), ("trees", 0.45), ("cnn_adapted", 0.65))]
        runs.append(rows)
    return load_benchmark("seed_spread").spread_rows(runs, over="folds")


def test_each_method_a_line_the_best_of_record_bold_the_adaptation_apart():
    table = load_benchmark("readme_table").readme_table(_folds()).splitlines()
    assert table[0] == ("| method | clean | 0 dB | contribution MAE, clean | "
                        "above the training speeds, clean | ms / record |")
    cnn, reference, trees, adapted = table[2:]
    # mean ± sd over the two folds (ddof=1): 0.71 ± 0.014; the best of each column bold
    assert cnn.split(" | ")[1:4] == ["**0.710 ± 0.014**", "**0.610 ± 0.014**",
                                     "**0.030 ± 0.000**"]
    assert "**" not in reference and reference.split(" | ")[1] == "0.610 ± 0.014"
    assert trees.split(" | ")[4] == "0.450"  # the operating split: one run's figure
    assert cnn.split(" | ")[4] == "**0.550**" and cnn.endswith("| 20 |")
    # the label-free adaptation fills its own column only, not bold though higher
    assert adapted.split(" | ")[1:5] == ["-", "-", "-", "*0.650*"]


def test_rows_without_the_clean_split_by_unit_are_refused():
    with pytest.raises(ValueError, match="no clean row"):
        load_benchmark("readme_table").readme_table(
            [r for r in _folds() if not math.isinf(r["snr_db"]) or r["split"] != "unit"])
