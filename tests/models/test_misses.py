"""benchmarks/misses.py: the errors of a diagnosis, by kind and by waviness order."""

import math

import numpy as np
import pytest

from tests.conftest import load_benchmark
from tests.test_train import schema2_dataset  # noqa: F401 - a fixture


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


def test_a_wavinesss_strongest_line_is_one_the_trees_read(bench):
    """docs/MODEL.md's rule: the ball pass whose load-zone harmonic |l Z - N| is least;
    each line is one of models.classical.tree_features.waviness_lines'."""
    import sim
    from models.classical.tree_features import waviness_lines

    case = sim.Case()
    freqs = sim.characteristic_frequencies(case.gearbox, case.bearing,
                                           sim.Operating(input_speed_rpm=1000.0))
    lines = waviness_lines(case, range(6, 13))
    for kind, part, orders in (("distributed_inner", "inner", range(6, 13)),
                               ("distributed_outer", "outer", range(6, 13)),
                               ("distributed_ball", "ball", (6, 8, 10, 12))):
        for n in orders:
            hz = bench.strongest_line_hz(case, kind, n, 1000.0)
            assert min(abs(hz - o * freqs.carrier) for o in lines[part][n]) < 1e-6, (kind, n)
    z = case.bearing.n_balls  # 7: order 7's outer lobes pass the load zone in step (m = 0)
    assert bench.strongest_line_hz(case, "distributed_outer", z, 1000.0) == pytest.approx(
        abs(freqs.bpfi - z * freqs.planet_relative))
    assert bench.strongest_line_hz(case, "distributed_inner", 10, 1000.0) == freqs.bpfi
    # every line scales with the speed (rigid kinematics)
    assert bench.strongest_line_hz(case, "distributed_outer", 6, 600.0) == pytest.approx(
        0.6 * bench.strongest_line_hz(case, "distributed_outer", 6, 1000.0))


def test_a_runs_decisions_are_read_from_its_predictions(bench, schema2_dataset,  # noqa: F811
                                                        tmp_path, capsys):
    import h5py

    with h5py.File(schema2_dataset, "r") as f:
        truth = f["labels/kinds"][:].astype(bool)
    rows = np.arange(len(truth))[::-1]  # in any order, as a run's test split
    decided = truth[rows].copy()
    first = np.flatnonzero(decided.any(axis=1))[0]
    decided[first] = False  # one record called healthy: each of its faults missed
    np.savez(tmp_path / "predictions.npz", **{
        "unit/record": rows, "unit/truth": truth[rows], "unit/cnn/inf/kinds": decided,
        "unit/cnn/0/kinds": truth[rows]})
    results = bench.from_predictions(tmp_path / "predictions.npz", str(schema2_dataset),
                                     "cnn")
    assert set(results) == {"inf", "0"}
    clean = results["inf"]
    assert clean["exact_match"] == pytest.approx(1 - 1 / len(truth))
    held = truth[rows[first]]
    for k, kind in enumerate(bench.FAULT_KINDS):
        row = clean["per_kind"][kind]
        assert (row["missed"], row["faults"]) == (int(held[k]), int(truth[:, k].sum()))
        if k in bench.DISTRIBUTED:  # every waviness in one bin of its line's frequency
            assert sum(n for _, n in row["by_line_hz"].values()) == row["faults"]
            assert sum(m for m, _ in row["by_line_hz"].values()) == row["missed"]
    assert results["0"]["exact_match"] == 1.0
    # another method, or another file's records: refused by name
    for argv, message in ((["--method", "trees"], "holds ['cnn']"),):
        with pytest.raises(SystemExit):
            bench.main(["--data", str(schema2_dataset), "--predictions",
                        str(tmp_path / "predictions.npz"), *argv])
        assert message in capsys.readouterr().err
    np.savez(tmp_path / "other.npz", **{"unit/record": rows, "unit/truth": ~truth[rows],
                                        "unit/cnn/inf/kinds": decided})
    with pytest.raises(ValueError, match="truth"):
        bench.from_predictions(tmp_path / "other.npz", str(schema2_dataset), "cnn")
