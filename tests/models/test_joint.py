"""The compound set decided jointly from the per-kind scores (models.learned.joint)."""

import numpy as np
import pytest

from models.learned.joint import JointDecision, class_ids, joint_check, kinds_of


def _leaky_scores(n: int, seed: int):
    """Kinds 0 and 1 at random; kind 1's score also rises with kind 0 (a leak), so that
    kind 0 alone and kind 1 alone give kind 1 the same score: no threshold on it tells
    them apart, the two scores together do. The other kinds absent, scored low."""
    rng = np.random.default_rng(seed)
    kinds = np.zeros((n, 6), bool)
    kinds[:, :2] = rng.random((n, 2)) < 0.5
    logit = np.full((n, 6), -4.0)
    logit[:, 0] = np.where(kinds[:, 0], 3.0, -3.0)
    logit[:, 1] = -3.0 + 3.0 * kinds[:, 0] + 3.0 * kinds[:, 1]
    logit += 0.3 * rng.standard_normal(logit.shape)
    return 1.0 / (1.0 + np.exp(-logit)), kinds


def test_class_ids_and_kinds_are_each_other_s_inverse():
    kinds = kinds_of(np.arange(64))
    np.testing.assert_array_equal(class_ids(kinds), np.arange(64))
    assert kinds[9].tolist() == [True, False, False, True, False, False]


def test_the_joint_decision_reads_what_per_kind_thresholds_cannot():
    """On held-out records of the leak: the joint decision gets nearly all right, per-kind
    thresholds lose the records where only one of the two kinds is present (about half
    of them); joint_check, on validation halves by unit, says so."""
    scores, kinds = _leaky_scores(800, 0)
    test_scores, test_kinds = _leaky_scores(400, 1)
    joint = JointDecision().fit(scores, kinds)
    assert set(joint.classes_.tolist()) == {0, 1, 2, 3}
    right = np.all(joint.decide(test_scores) == test_kinds, axis=1).mean()
    assert right > 0.97
    units = np.arange(800) // 20
    check = joint_check(scores, kinds, units)
    assert check["best"] == "joint"
    assert check["exact_match"]["joint"] > 0.97
    assert check["exact_match"]["thresholds"] < 0.85


def test_where_the_kinds_are_independent_the_thresholds_are_not_beaten():
    """Kinds independent and their scores each its own: per-kind thresholds are already
    the best decision; the joint one does as well within sampling noise, not better."""
    rng = np.random.default_rng(2)
    kinds = rng.random((1000, 6)) < 0.3
    scores = 1 / (1 + np.exp(-(np.where(kinds, 1.5, -1.5) + rng.standard_normal(kinds.shape))))
    check = joint_check(scores, kinds, np.arange(1000) // 25)
    assert check["exact_match"]["joint"] <= check["exact_match"]["thresholds"] + 0.03


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="C = 0: accepted > 0"):
        JointDecision(C=0)
    with pytest.raises(ValueError, match=r"scores of shape \(5, 4\): accepted \(n_records, 6\)"):
        JointDecision().fit(np.full((5, 4), 0.5), np.zeros((5, 6), bool))
    one = JointDecision().fit(np.full((3, 6), 0.2), np.zeros((3, 6), bool))
    assert not one.decide(np.full((2, 6), 0.9)).any()  # one class seen: that class
