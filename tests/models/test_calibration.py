"""Calibration of the presence probabilities (models.learned.calibration): ECE, temperature,
figure."""

import json
import math

import numpy as np
import pytest
from matplotlib.image import imread
from scipy.special import expit, logit
from sklearn.metrics import log_loss

from models.learned.calibration import (
    apply_temperature,
    calibration_report,
    expected_calibration_error,
    fit_temperature,
    reliability_curve,
    reliability_diagram,
)
from sim import FAULT_KINDS

# Ten probabilities in 5 equal-width bins, edges 0, .2, .4, .6, .8, 1 (bin b holds
# (edge_b, edge_b+1], the first [0, .2]), none on an edge:
P = np.array([0.05, 0.15, 0.25, 0.30, 0.35, 0.55, 0.70, 0.75, 0.85, 0.95])
Y = np.array([0, 1, 0, 0, 1, 1, 0, 1, 0, 1])
# bin       count  mean predicted (conf)   fraction positive (acc)  |acc - conf|  weight * gap
# [0, .2]   2      (.05 + .15)/2 = .10     1/2                      .40           .2 * .40 = .080
# (.2, .4]  3      (.25+.30+.35)/3 = .30   1/3                      1/30          .3 / 30  = .010
# (.4, .6]  1      .55                     1                        .45           .1 * .45 = .045
# (.6, .8]  2      (.70 + .75)/2 = .725    1/2                      .225          .2 * .225 = .045
# (.8, 1]   2      (.85 + .95)/2 = .90     1/2                      .40           .2 * .40 = .080
# ECE = .080 + .010 + .045 + .045 + .080 = .26 (the unweighted mean of the gaps: .3017)
HAND_ECE = 0.26


def test_the_ece_of_a_hand_computed_case():
    assert expected_calibration_error(P, Y, n_bins=5) == pytest.approx(HAND_ECE, abs=1e-12)
    rel = reliability_curve(P, Y, n_bins=5)
    assert rel.counts.tolist() == [2, 3, 1, 2, 2]
    np.testing.assert_allclose(rel.mean_predicted, [0.10, 0.30, 0.55, 0.725, 0.90], atol=1e-12)
    np.testing.assert_allclose(rel.fraction_positive, [1 / 2, 1 / 3, 1, 1 / 2, 1 / 2],
                               atol=1e-12)
    np.testing.assert_allclose(rel.edges, np.linspace(0, 1, 6))


def test_a_probability_on_an_edge_counts_in_the_bin_below_as_in_sklearn():
    # .2 and .8 are exact edges (1 * .2 and 4 * .2 in floating point): bins 0 and 3.
    rel = reliability_curve([0.2, 0.8, 0.9], [1, 0, 1], n_bins=5)
    assert rel.counts.tolist() == [1, 0, 0, 1, 1]
    assert np.isnan(rel.mean_predicted[[1, 2]]).all()
    # ECE = (1/3)|1 - .2| + (1/3)|0 - .8| + (1/3)|1 - .9| = 1.7 / 3
    assert rel.ece == pytest.approx(1.7 / 3, abs=1e-12)


def test_a_perfectly_calibrated_construction_has_zero_ece():
    # Each of the 15 bins' centres p_b = (2b + 1) / 30, repeated m = 30 times with
    # exactly p_b * m = 2b + 1 positives: acc_b = conf_b in every bin.
    m, rows_p, rows_y = 30, [], []
    for b in range(15):
        rows_p += [(2 * b + 1) / 30] * m
        rows_y += [1] * (2 * b + 1) + [0] * (m - 2 * b - 1)
    p, y = np.array(rows_p), np.array(rows_y)
    assert expected_calibration_error(p, y) < 1e-12
    # As six kinds of 75 records each: pooled, per kind and their mean, all zero.
    p6, y6 = p.reshape(75, 6), y.reshape(75, 6)
    assert expected_calibration_error(p6, y6) < 1e-12


def test_a_constant_half_on_thirty_percent_positives_has_ece_one_fifth():
    y = np.r_[np.ones(30), np.zeros(70)]
    # One bin, all 100 at conf .5, acc .3: ECE = |.3 - .5| = .2.
    assert expected_calibration_error(np.full(100, 0.5), y) == pytest.approx(0.2, abs=1e-12)


def test_per_kind_and_pooled_ece():
    p2 = np.c_[P, np.full(10, 0.5)]
    y2 = np.c_[Y, np.r_[np.ones(3), np.zeros(7)]]   # second kind: .5 on 30 % positives
    per_kind = expected_calibration_error(p2, y2, n_bins=5, average=None)
    np.testing.assert_allclose(per_kind, [HAND_ECE, 0.2], atol=1e-12)
    assert expected_calibration_error(p2, y2, n_bins=5, average="macro") == pytest.approx(
        (HAND_ECE + 0.2) / 2, abs=1e-12)
    assert expected_calibration_error(p2, y2, n_bins=5) == pytest.approx(
        expected_calibration_error(p2.ravel(), y2.ravel(), n_bins=5), abs=1e-15)


def test_quantile_bins_hold_equal_counts():
    p = np.linspace(0.005, 0.995, 100)
    rel = reliability_curve(p, p > 0.5, n_bins=5, strategy="quantile")
    assert rel.counts.tolist() == [20] * 5


def over_confident(seed, n=2000, scale=3.0):
    """(z, y): logits ``scale`` times the true ones, the labels drawn from the true ones."""
    rng = np.random.default_rng(seed)
    z_true = rng.normal(0.0, 1.5, (n, len(FAULT_KINDS)))
    y = rng.random(z_true.shape) < expit(z_true)
    return scale * z_true, y


def test_temperature_scaling_undoes_over_confidence():
    z, y = over_confident(0)
    t = fit_temperature(z, y, logits=True)
    # Tolerance from the sample size: the MLE of beta = 1/T has standard error
    # 1/sqrt(I), I = sum z^2 s(1 - s) at s = sigmoid(z / 3) the observed Fisher
    # information of all 12,000 labels; by the delta method SE(T) = T^2 SE(beta),
    # about 0.06 here. Four standard errors.
    s = expit(z / 3.0)
    se = 9.0 / math.sqrt(np.sum(z ** 2 * s * (1 - s)))
    assert abs(t - 3.0) < 4 * se, (t, se)
    assert se < 0.1
    # On the probabilities, the T of the logits clipped at logit(1 - 1e-7) = 16.1, where
    # a few of these (|z| up to 18) lie; close to the unclipped one.
    bound = logit(1 - 1e-7)
    t_p = fit_temperature(expit(z), y)
    assert t_p == pytest.approx(fit_temperature(np.clip(z, -bound, bound), y, logits=True),
                                rel=1e-4)
    assert abs(t_p - t) < se
    # The validation cross-entropy is not higher than at T = 1 ...
    bce = [log_loss(y.ravel(), apply_temperature(z, temp, logits=True).ravel(), labels=[0, 1])
           for temp in (1.0, t)]
    assert bce[1] <= bce[0]
    # ... and the ECE of an independent test draw falls.
    z_test, y_test = over_confident(1)
    before = expected_calibration_error(expit(z_test), y_test)
    after = expected_calibration_error(apply_temperature(z_test, t, logits=True), y_test)
    assert after < before / 3, (before, after)


def test_per_kind_temperatures():
    z, y = over_confident(2)
    t = fit_temperature(z, y, logits=True, per_kind=True)
    assert t.shape == (len(FAULT_KINDS),)
    # Each on 2,000 labels: sqrt(6) times the shared T's standard error, about 0.1.
    np.testing.assert_allclose(t, 3.0, atol=0.4)
    scaled = apply_temperature(z, t, logits=True)
    np.testing.assert_allclose(scaled[:, 2], expit(z[:, 2] / t[2]))


def test_unit_temperature_leaves_probabilities_unchanged():
    p = np.random.default_rng(3).uniform(1e-3, 1 - 1e-3, (50, 6))
    np.testing.assert_allclose(apply_temperature(p, 1.0), p, rtol=0, atol=1e-12)
    np.testing.assert_allclose(apply_temperature(p, np.ones(6)), p, rtol=0, atol=1e-12)
    # The ends are clipped to [1e-7, 1 - 1e-7] before the logit, as in the fit.
    np.testing.assert_allclose(apply_temperature([0.0, 1.0], 1.0), [1e-7, 1 - 1e-7], atol=1e-15)


def test_the_report_is_json_and_scores_test_before_and_after():
    z_val, y_val = over_confident(4, n=1000)
    z_test, y_test = over_confident(5, n=1000)
    report = calibration_report(expit(z_val), y_val, expit(z_test), y_test)
    json.dumps(report, allow_nan=False)
    assert report["temperature"] == pytest.approx(3.0, abs=0.3)
    assert (report["n_val"], report["n_test"], report["n_bins"]) == (1000, 1000, 15)
    for key in ("ece", "brier", "validation_bce"):
        assert report[key]["after"] < report[key]["before"], key
    assert list(report["per_kind"]) == list(FAULT_KINDS)
    assert report["per_kind"][FAULT_KINDS[0]]["ece"]["after"] < \
        report["per_kind"][FAULT_KINDS[0]]["ece"]["before"]
    per_kind = calibration_report(expit(z_val), y_val, expit(z_test), y_test,
                                  per_kind_temperature=True)
    assert list(per_kind["temperature"]) == list(FAULT_KINDS)


@pytest.mark.parametrize("call, message", [
    (lambda: expected_calibration_error([0.5, 1.2], [0, 1]),
     r"probabilities holds values in \[0.5, 1.2\]: accepted probabilities in \[0, 1\]"),
    (lambda: expected_calibration_error([0.5, np.nan], [0, 1]), "non-finite"),
    (lambda: expected_calibration_error([0.5, 0.2], [0, 1, 1]),
     r"truth has shape \(3,\): accepted \(2,\)"),
    (lambda: expected_calibration_error([0.5, 0.2], [0, 2]), "other than 0 and 1"),
    (lambda: expected_calibration_error([0.5], [1], n_bins=0), "n_bins = 0: accepted"),
    (lambda: expected_calibration_error([0.5], [1], strategy="equal"), "strategy = 'equal'"),
    (lambda: expected_calibration_error([0.5], [1], average="weighted"), "average = "),
    (lambda: expected_calibration_error([], []), r"shape \(0,\)"),
    (lambda: apply_temperature([0.5], 0.0), "temperature = 0.0: accepted finite values > 0"),
    (lambda: apply_temperature([0.5], -2), "accepted finite values > 0"),
    (lambda: apply_temperature([0.5], np.inf), "accepted finite values > 0"),
    (lambda: apply_temperature(np.full((2, 6), 0.5), [1.0, 2.0]),
     r"temperature has shape \(2,\): accepted a scalar or \(6,\)"),
    (lambda: apply_temperature([-0.1, 0.5], 1.0), r"scores holds values in \[-0.1, 0.5\]"),
    (lambda: fit_temperature([0.2, 0.7], [0, 1], bounds=(0, 10)), "bounds = "),
    (lambda: fit_temperature([np.inf, 0.0], [0, 1], logits=True), "finite logits"),
    (lambda: calibration_report(np.full((4, 6), 0.5), np.zeros((4, 6)),
                                np.full((4, 5), 0.5), np.zeros((4, 5))),
     "the same kinds"),
])
def test_bad_inputs_are_refused_with_what_is_accepted(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_separated_validation_scores_warn_of_the_bound():
    with pytest.warns(RuntimeWarning, match="on the bound"):
        t = fit_temperature([0.1, 0.2, 0.8, 0.9], [0, 0, 1, 1])
    assert t == pytest.approx(1e-2, rel=1e-2)


@pytest.mark.parametrize("after, shape", [(False, (500, 500, 4)), (True, (500, 1000, 4))])
def test_the_reliability_diagram_is_a_readable_png(tmp_path, after, shape):
    z, y = over_confident(6, n=300)
    t = fit_temperature(z, y, logits=True)
    path = reliability_diagram(expit(z), y, tmp_path / "reliability.png",
                               after=apply_temperature(z, t, logits=True) if after else None,
                               temperature=t, dpi=100)
    assert path == tmp_path / "reliability.png" and path.stat().st_size > 0
    image = imread(path)
    assert image.shape == shape
    assert image[..., :3].std() > 0.05   # drawn, not blank
