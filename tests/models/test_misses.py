"""benchmarks/misses.py: the errors of a diagnosis, by kind and by waviness order."""

import math

import numpy as np
import pytest

from tests.conftest import load_benchmark


@pytest.fixture(scope="module")
def bench():
    return load_benchmark("misses")


def test_misses_counts_each_error_where_it_falls(bench):
    nan = math.nan
    # kinds: distributed_inner, distributed_outer, distributed_ball, localized_*
    truth = np.array([[1, 0, 0, 0, 0, 0],    # inner waviness, order 6: missed
                      [1, 0, 0, 0, 0, 0],    # inner waviness, order 6: found
                      [1, 1, 0, 0, 0, 0],    # inner order 9 found, outer missed
                      [0, 0, 0, 1, 0, 0],    # inner spall: a false alarm of ball waviness
                      [0, 0, 0, 0, 0, 0]], bool)
    predicted = np.array([[0, 0, 0, 0, 0, 0],
                          [1, 0, 0, 0, 0, 0],
                          [1, 0, 0, 0, 0, 0],
                          [0, 0, 1, 1, 0, 0],
                          [0, 0, 0, 0, 0, 0]], bool)
    order = np.full((5, 6), nan)
    amplitude = np.full((5, 6), nan)
    order[:3, 0] = [6, 6, 9]
    amplitude[:3, 0] = [0.5e-6, 2.5e-6, 1.5e-6]
    order[2, 1], amplitude[2, 1] = 10, 1.0e-6
    result = bench.misses(truth, predicted, order, amplitude)
    assert result["records"] == 5
    assert result["exact_match"] == pytest.approx(2 / 5)
    assert result["race_only"] == 2               # records 0 and 2, not 3 (ball waviness)
    inner = result["per_kind"]["distributed_inner"]
    assert (inner["faults"], inner["missed"], inner["false_alarms"]) == (3, 1, 0)
    assert inner["by_order"] == {6: [1, 2], 9: [0, 1]}
    assert inner["missed_amplitude"] == pytest.approx(0.5e-6)
    assert inner["found_amplitude"] == pytest.approx(2.0e-6)   # median of 2.5 and 1.5 um
    assert result["per_kind"]["distributed_outer"]["by_order"] == {10: [1, 1]}
    assert result["per_kind"]["distributed_outer"]["found_amplitude"] is None
    assert result["per_kind"]["distributed_ball"]["false_alarms"] == 1
    assert "by_order" not in result["per_kind"]["localized_inner"]
    text = bench.report(result, math.inf)
    assert text.startswith("clean: exact match 0.400 over 5 records; 2 wrong")
    assert "missed by order 6:1/2 9:0/1" in text


def test_missing_files_are_refused_before_any_work(bench, tmp_path, capsys):
    with pytest.raises(SystemExit):
        bench.main(["--data", str(tmp_path / "none.h5"), "--checkpoint", str(tmp_path / "x.pt")])
    err = capsys.readouterr().err
    assert "--data" in err and "none.h5: no such file" in err
