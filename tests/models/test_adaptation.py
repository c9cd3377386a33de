"""The label-free adaptation to a new condition (issue 39): the healthy shift, the healthy
runs it reads, and the benchmark's cnn_adapted row."""

import argparse
import math

import numpy as np
import pytest
from scipy.special import expit, logit

from benchmarks.support.adapted import healthy_runs, healthy_shift
from models.learned.adaptation import HealthyShift, healthy_pairs
from tests.conftest import load_benchmark


def test_the_shift_undoes_an_affine_change_of_the_healthy_logits_exactly():
    rng = np.random.default_rng(0)
    source = rng.normal(size=(41, 6)) * [1, 2, 3, 1, 1, 0.5]
    target = 3.0 - 0.5 + 2.5 * source  # every kind moved and widened alike
    shift = HealthyShift.fit(source, target)
    np.testing.assert_allclose(shift.apply(target), source, atol=1e-12)
    np.testing.assert_allclose(shift.ratio(), 1 / 2.5)
    # any score is carried by the same map: a threshold set at the source keeps its
    # share of healthy runs above it at the target
    t = np.percentile(source, 88, axis=0)  # between two runs, not on one
    above = np.mean(shift.apply(target) > t, axis=0)
    np.testing.assert_array_equal(above, np.mean(source > t, axis=0))


def test_a_kind_whose_healthy_logits_do_not_spread_is_only_shifted():
    source = np.column_stack([np.zeros(5), np.arange(5.0)])
    target = np.column_stack([np.full(5, 2.0), 10 + 2 * np.arange(5.0)])
    shift = HealthyShift.fit(source, target)
    np.testing.assert_allclose(shift.ratio(), [1.0, 0.5])
    np.testing.assert_allclose(shift.apply([[3.0, 14.0]]), [[1.0, 2.0]])


def test_the_shift_on_probabilities_is_the_shift_of_their_logits():
    rng = np.random.default_rng(1)
    p_source, p_target = expit(rng.normal(size=(20, 6))), expit(rng.normal(1, 2, (30, 6)))
    shift = HealthyShift.of_scores(p_source, p_target)
    np.testing.assert_allclose(shift.probabilities(p_target),
                               expit(HealthyShift.fit(logit(p_source), logit(p_target))
                                     .apply(logit(p_target))), rtol=1e-12)


@pytest.mark.parametrize("source, target, message", [
    (np.zeros((1, 6)), np.zeros((3, 6)), "source_logits has shape"),
    (np.zeros((3, 6)), np.zeros((3, 5)), "kinds"),
    (np.zeros((3, 6)), np.full((3, 6), np.nan), "target_logits holds non-finite"),
])
def test_the_shift_refuses_too_few_runs_other_kinds_and_non_finite_logits(source, target,
                                                                          message):
    with pytest.raises(ValueError, match=message):
        HealthyShift.fit(source, target)


def test_healthy_pairs_read_each_record_once_against_another_of_its_unit_and_condition():
    ids = np.arange(100, 111)
    units = np.array([1, 1, 1, 2, 2, 1, 1, 3, 2, 2, 4])
    speed = np.array([600, 600, 600, 600, 600, 800, 800, 600, 800, 800, 600])
    conditions = np.column_stack([speed, np.full(11, 100.0)])
    runs, partners = healthy_pairs(ids, units, conditions, seed=3)
    # groups: unit 1 at 600 (3), unit 2 at 600 (2), unit 1 at 800 (2), unit 2 at 800 (2);
    # units 3 and 4 have one record each, so no healthy run
    assert sorted(runs) == sorted(partners) == sorted(set(ids) - {107, 110})
    where = {int(i): k for k, i in enumerate(ids)}
    for run, partner in zip(runs, partners, strict=True):
        assert run != partner
        assert units[where[run]] == units[where[partner]]
        assert speed[where[run]] == speed[where[partner]]
    again = healthy_pairs(ids, units, conditions, seed=3)
    assert np.array_equal(again[0], runs) and np.array_equal(again[1], partners)
    empty = healthy_pairs(ids[:1], units[:1], conditions[:1])
    assert empty[0].size == empty[1].size == 0


class MeanSpeedCNN:
    """A stand-in network: each kind's logit grows with the record's mean speed over its
    reference's (k + 1) times, plus its level, so a faster condition moves every healthy
    score."""

    def __init__(self, speed_gain=0.02):
        self.gain = speed_gain
        self.thresholds_ = np.full(6, 0.5)

    def record_outputs(self, records):
        level = records.signals.mean(axis=1) * self.gain
        z = level[:, None] * np.arange(1, 7) + (records.signals - records.references).std(
            axis=1)[:, None]
        return expit(z - 2.0), np.zeros_like(z)


def _data(rng, n_per_group=4):
    """Records of three units at two conditions (600 and 1200 rpm), n_per_group each."""
    units, speed = np.meshgrid(np.arange(3), [600.0, 1200.0])
    units = np.repeat(units.ravel(), n_per_group)
    speed = np.repeat(speed.ravel(), n_per_group)
    n = len(units)
    base = speed[:, None] * 2 * np.pi / 60 / 4  # a carrier speed [rad/s]
    signals = base + rng.normal(0, 0.1, (n, 256))
    references = base + rng.normal(0, 0.1, (n, 256))
    kinds = rng.random((n, 6)) < 0.3
    return {"signals": signals, "references": references, "fs": 1000.0,
            "operating": np.column_stack([speed, np.full(n, 100.0)]), "unit": units,
            "kinds": kinds, "contributions": kinds / np.maximum(kinds.sum(1, keepdims=True), 1),
            "index": np.arange(n)}


def test_the_benchmark_carries_the_healthy_runs_at_the_test_condition_onto_validations():
    rng = np.random.default_rng(2)
    data = _data(rng)
    val = np.flatnonzero(data["operating"][:, 0] == 600)
    test = np.flatnonzero(data["operating"][:, 0] == 1200)
    cnn = MeanSpeedCNN()
    shift, counts = healthy_shift(cnn, data, val, test, math.inf, seed=0,
                                  power=lambda ids: None)
    assert counts == [len(val), len(test)]  # every record there has a partner
    runs_val, _ = healthy_runs(data, val, 0)
    runs_test, _ = healthy_runs(data, test, 0)
    z_val = logit(cnn.record_outputs(runs_val)[0])
    z_test = logit(cnn.record_outputs(runs_test)[0])
    assert np.all(np.median(z_test, 0) > np.median(z_val, 0) + 0.25)  # the speed moved them
    np.testing.assert_allclose(np.median(shift.apply(z_test), 0), np.median(z_val, 0),
                               atol=1e-9)
    # no fault label is read: other truth, the same shift
    data["kinds"] = ~data["kinds"]
    again, _ = healthy_shift(cnn, data, val, test, math.inf, seed=0, power=lambda ids: None)
    np.testing.assert_array_equal(again.apply(z_test), shift.apply(z_test))
    with pytest.raises(ValueError, match="--cnn-adapt-healthy: 0 healthy runs"):
        healthy_shift(cnn, data, val[::4], test, math.inf, seed=0, power=lambda ids: None)


def test_the_adapted_row_decides_by_the_cnns_thresholds_on_the_carried_scores(tmp_path):
    from models.base import Records

    bench = load_benchmark("diagnosis")
    rng = np.random.default_rng(4)
    data = _data(rng)
    val = np.flatnonzero(data["operating"][:, 0] == 600)
    test = np.flatnonzero(data["operating"][:, 0] == 1200)
    cnn = MeanSpeedCNN()
    records = Records.from_arrays(data, test)
    row = {"split": "operating", "method": "cnn", "snr_db": math.inf, "exact_match": 0.0,
           "seconds_per_record": 1e-3, "calibration": None, "n_test": len(test)}
    right, predictions = {}, {}
    args = argparse.Namespace(seed=0, out=str(tmp_path))
    adapted = bench.adapted_row(cnn, row, records, data, val, None, test, math.inf, args,
                                "operating", lambda ids: None, right, predictions)
    shift, _ = healthy_shift(cnn, data, val, test, math.inf, 0, lambda ids: None)
    carried = shift.probabilities(cnn.record_outputs(records)[0])
    decided = carried > cnn.thresholds_
    np.testing.assert_array_equal(predictions["operating/cnn_adapted/inf/kinds"], decided)
    assert adapted["method"] == "cnn_adapted" and adapted["paired"] is None
    assert adapted["exact_match"] == pytest.approx(np.mean(np.all(
        decided == data["kinds"][test], axis=1)))
    assert adapted["adaptation"]["runs_test"] == len(test)
    assert adapted["adaptation"]["fault_labels_read"].startswith("none")
    np.testing.assert_array_equal(right["cnn_adapted", math.inf],
                                  np.all(decided == data["kinds"][test], axis=1))


def test_the_adapted_row_is_refused_without_an_operating_checkpoint(tmp_path, capsys):
    bench = load_benchmark("diagnosis")
    for extra in ([], ["--cnn-operating-checkpoint", "x.pt", "--no-operating-split"]):
        with pytest.raises(SystemExit):
            bench.main(["--data", str(tmp_path / "d.h5"), "--out", str(tmp_path / "out"),
                        "--cnn-adapt-healthy", *extra])
        assert "--cnn-adapt-healthy: accepted with --cnn-operating-checkpoint" in \
            capsys.readouterr().err
    assert not (tmp_path / "out").exists()
