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
                      [0, 0, 0, 1, 1, 0],    # outer spall (small) missed beside an inner one
                      [0, 0, 0, 1, 1, 0],    # both spalls found
                      [0, 0, 0, 0, 0, 0]], bool)
    predicted = np.array([[0, 0, 0, 0, 0, 0],
                          [1, 0, 0, 0, 0, 0],
                          [1, 0, 0, 0, 0, 0],
                          [0, 0, 1, 1, 0, 0],
                          [0, 0, 0, 1, 0, 1],    # ... and a false alarm of ball spall
                          [0, 0, 0, 1, 1, 0],
                          [0, 0, 0, 0, 0, 0]], bool)
    order, amplitude, width, depth = (np.full((7, 6), nan) for _ in range(4))
    contributions = np.zeros((7, 6))
    order[:3, 0] = [6, 6, 9]
    amplitude[:3, 0] = [0.5e-6, 2.5e-6, 1.5e-6]
    order[2, 1], amplitude[2, 1] = 10, 1.0e-6
    width[3:6, 3], depth[3:6, 3] = 1.0e-3, 20e-6
    width[4:6, 4], depth[4:6, 4] = [0.5e-3, 1.5e-3], [12e-6, 30e-6]
    contributions[4:6, 3:5] = [[0.8, 0.2], [0.4, 0.6]]
    contributions[3, 3] = 1.0
    labels = {"order": order, "amplitude": amplitude, "width": width, "depth": depth,
              "contributions": contributions}
    result = bench.misses(truth, predicted, labels)
    assert result["records"] == 7
    assert result["exact_match"] == pytest.approx(3 / 7)
    assert result["race_only"] == 2               # records 0 and 2, not 3 (ball waviness)
    inner = result["per_kind"]["distributed_inner"]
    assert (inner["faults"], inner["missed"], inner["false_alarms"]) == (3, 1, 0)
    assert inner["by_order"] == {6: [1, 2], 9: [0, 1]}
    assert inner["missed_amplitude"] == pytest.approx(0.5e-6)
    assert inner["found_amplitude"] == pytest.approx(2.0e-6)   # median of 2.5 and 1.5 um
    assert result["per_kind"]["distributed_outer"]["by_order"] == {10: [1, 1]}
    assert result["per_kind"]["distributed_outer"]["found_amplitude"] is None
    assert result["per_kind"]["distributed_ball"]["false_alarms"] == 1
    assert result["per_kind"]["distributed_ball"]["false_alarms_beside"]["localized_inner"] == 1
    assert "by_order" not in result["per_kind"]["localized_inner"]
    outer = result["per_kind"]["localized_outer"]
    assert (outer["faults"], outer["missed"], outer["false_alarms"]) == (2, 1, 0)
    assert outer["missed_beside"]["localized_inner"] == [1, 2]
    assert outer["missed_beside"]["localized_ball"] == [0, 0]
    assert (outer["missed_width"], outer["missed_depth"]) == pytest.approx((0.5e-3, 12e-6))
    assert (outer["found_width"], outer["found_depth"]) == pytest.approx((1.5e-3, 30e-6))
    assert (outer["missed_contributions"], outer["found_contributions"]) == pytest.approx(
        (0.2, 0.6))
    ball = result["per_kind"]["localized_ball"]
    assert ball["false_alarms_beside"] == {"distributed_inner": 0, "distributed_outer": 0,
                                           "distributed_ball": 0, "localized_inner": 1,
                                           "localized_outer": 1}
    assert result["per_kind"]["localized_inner"]["missed_width"] is None   # none missed
    text = bench.report(result, math.inf)
    assert text.startswith("clean: exact match 0.429 over 7 records; 2 wrong")
    assert "missed by order 6:1/2 9:0/1" in text
    assert "missed 0.50 mm x 12.0 um, contribution 0.20, found 1.50 mm x 30.0 um" in text
    outer_line = next(line for line in text.splitlines() if "localized_outer " in line)
    assert outer_line.endswith("; missed beside localized_inner 1/2")
    assert "false alarms beside localized_inner 1, localized_outer 1" in text


def test_missing_files_are_refused_before_any_work(bench, tmp_path, capsys):
    with pytest.raises(SystemExit):
        bench.main(["--data", str(tmp_path / "none.h5"), "--checkpoint", str(tmp_path / "x.pt")])
    err = capsys.readouterr().err
    assert "--data" in err and "none.h5: no such file" in err
