"""The exact match split by same-part compounds (models.metrics)."""

import numpy as np
import pytest

from models.base import Diagnosis
from models.metrics import evaluate, same_part_compound
from sim import FAULT_KINDS


def multi_hot(*records):
    out = np.zeros((len(records), len(FAULT_KINDS)), bool)
    for i, kinds in enumerate(records):
        out[i, [FAULT_KINDS.index(k) for k in kinds]] = True
    return out


def test_same_part_compounds_are_a_waviness_and_a_spall_of_one_part():
    truth = multi_hot(("distributed_inner", "localized_inner"),
                      ("distributed_outer", "localized_outer", "distributed_ball"),
                      ("distributed_ball", "localized_ball"),
                      ("distributed_inner", "localized_outer"),    # different parts
                      ("localized_inner", "localized_outer", "localized_ball"),
                      ("distributed_inner", "distributed_outer", "distributed_ball"),
                      ())
    assert same_part_compound(truth).tolist() == [True, True, True, False, False, False, False]


def test_the_exact_match_is_split_by_same_part_compound():
    truth = multi_hot(("distributed_inner", "localized_inner"),       # same part, missed
                      ("distributed_outer", "localized_outer"),       # same part, right
                      ("distributed_inner", "localized_outer"),       # other, right
                      ("localized_ball",),                            # other, wrong
                      ("localized_ball",))                            # other, right
    pred = truth.copy()
    pred[0, FAULT_KINDS.index("distributed_inner")] = False
    pred[3, FAULT_KINDS.index("distributed_ball")] = True
    d = Diagnosis(kinds=pred, scores=pred * 0.8 + 0.1, contributions=pred / np.maximum(
        pred.sum(1, keepdims=True), 1))
    split = evaluate(d, truth)["by_compound"]
    assert split["same_part"] == {"records": 2, "exact_match": 0.5}
    assert split["other"]["records"] == 3
    assert split["other"]["exact_match"] == 2 / 3
    none = evaluate(Diagnosis(pred[2:], pred[2:] * 1.0, pred[2:] * 1.0), truth[2:])
    assert none["by_compound"]["same_part"]["records"] == 0
    assert np.isnan(none["by_compound"]["same_part"]["exact_match"])


def test_the_contribution_mae_of_compounds_is_split_by_their_interaction():
    """Hand-computed: the MAE over compounds only (a single fault's share is 1 and says
    nothing more than its presence), and over those whose faults superpose
    (interaction < 0.1) and those that interact."""
    truth = multi_hot(("distributed_inner", "localized_outer"),   # superposing
                      ("distributed_outer", "localized_ball"),    # interacting
                      ("localized_ball",))                        # a single fault
    i, o = FAULT_KINDS.index("distributed_inner"), FAULT_KINDS.index("localized_outer")
    do, b = FAULT_KINDS.index("distributed_outer"), FAULT_KINDS.index("localized_ball")
    shares = np.zeros((3, 6))
    shares[0, [i, o]] = [0.8, 0.2]
    shares[1, [do, b]] = [0.5, 0.5]
    shares[2, b] = 1.0
    guess = shares.copy()
    guess[0, [i, o]] = [0.7, 0.3]          # |0.1| twice
    guess[1, [do, b]] = [0.9, 0.1]         # |0.4| twice
    guess[2, b] = 1.0                      # 0
    d = Diagnosis(kinds=truth, scores=truth * 0.9, contributions=guess)
    out = evaluate(d, truth, shares, interaction=[0.02, 0.35, 0.0])
    assert out["contribution_mae"] == pytest.approx((0.1 * 2 + 0.4 * 2 + 0) / 5)
    assert out["contribution_mae_compound"] == pytest.approx(0.25)
    assert out["by_interaction"]["superposing"] == {"records": 1,
                                                    "contribution_mae": pytest.approx(0.1)}
    assert out["by_interaction"]["interacting"] == {"records": 1,
                                                    "contribution_mae": pytest.approx(0.4)}
    assert "by_interaction" not in evaluate(d, truth, shares)
    with pytest.raises(ValueError, match=r"interaction has shape \(2,\): accepted \(3,\)"):
        evaluate(d, truth, shares, interaction=[0.0, 0.1])


def test_brier_score_its_skill_and_the_false_alarm_rate_at_90_percent_detection():
    """By hand, on ten records of one kind (four with it): the Brier score is the mean
    squared error of the scores, its skill 1 - BS / (0.4 x 0.6), and the false-alarm
    rate at the lowest threshold that detects 90 % of the four (all four: the score
    0.3 of the last one flags the two clean records scored 0.35 and 0.5 of six)."""
    truth = np.zeros((10, 6), bool)
    truth[:4, 0] = True
    scores = np.zeros((10, 6))
    scores[:, 0] = [0.9, 0.8, 0.7, 0.3, 0.5, 0.35, 0.2, 0.1, 0.1, 0.0]
    diagnosis = Diagnosis(kinds=scores > 0.5, scores=scores, contributions=np.zeros((10, 6)))
    kind = evaluate(diagnosis, truth)["per_kind"][FAULT_KINDS[0]]
    brier = np.mean((scores[:, 0] - truth[:, 0]) ** 2)
    assert kind["brier"] == pytest.approx(brier, abs=1e-15)
    assert kind["brier_skill"] == pytest.approx(1 - brier / 0.24, abs=1e-12)
    assert kind["false_alarm_at_detection"] == pytest.approx(2 / 6)
    scores[:, 0] = truth[:, 0]  # perfect: no false alarm, skill 1
    perfect = evaluate(Diagnosis(kinds=truth, scores=scores, contributions=scores), truth)
    assert perfect["per_kind"][FAULT_KINDS[0]]["false_alarm_at_detection"] == 0.0
    assert perfect["per_kind"][FAULT_KINDS[0]]["brier_skill"] == 1.0
    # a kind no record holds has no skill or false-alarm rate to read
    assert np.isnan(perfect["per_kind"][FAULT_KINDS[1]]["brier_skill"])
