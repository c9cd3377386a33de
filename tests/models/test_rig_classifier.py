"""models.rig.classifier: the window classifier trained on the simulated rig."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import sim
from datasets import rig_records as rr
from models.rig.classifier import CLASSES, RigClassifier, feature_names

CHECKPOINT = (Path(__file__).resolve().parents[2] / "docs" / "real_data" / "rig_classifier"
              / "rig_classifier.npz")


@pytest.fixture(scope="module")
def tiny():
    """6 training and 3 held-out records per class of the CWRU rig, 1 s each."""
    train = rr.generate(6, 11, rigs=("cwru_6205_de",), duration=1.0)
    test = rr.generate(3, 11, rigs=("cwru_6205_de",), duration=1.0, first_index=100)
    clf = RigClassifier(model="logistic", window=0.25).fit(train)
    return clf, test


def test_beats_chance_on_held_out_simulated_records(tiny):
    clf, test = tiny
    right = [np.mean(clf.predict(r.signal, r.fs, r.shaft_hz, r.rig) == r.label) for r in test]
    # chance is 1/4; 12 records of 4 windows each
    assert np.mean(right) > 0.5


def test_features_are_ratios_gain_free(tiny):
    clf, test = tiny
    r = test[1]
    a = clf.features(r.signal, r.fs, r.shaft_hz, r.rig)
    b = clf.features(1e3 * r.signal, r.fs, r.shaft_hz, r.rig)
    assert a.shape == (4, len(feature_names(clf.harmonics)))
    np.testing.assert_allclose(a, b, rtol=1e-6, atol=1e-6)


def test_save_load_round_trip(tiny, tmp_path):
    clf, test = tiny
    path = clf.save(tmp_path / "c.npz")
    back = RigClassifier.load(path)
    assert path.stat().st_size < 3e6
    for r in test[:4]:
        np.testing.assert_array_equal(back.predict_proba(r.signal, r.fs, r.shaft_hz, r.rig),
                                      clf.predict_proba(r.signal, r.fs, r.shaft_hz, r.rig))
    meta = back.meta()
    assert meta["window_s"] == 0.25 and list(meta["bearings"]) == ["cwru_6205_de"]
    assert meta["classes"] == list(CLASSES)


def test_refusals_name_the_field(tiny):
    clf, test = tiny
    r = test[0]
    with pytest.raises(ValueError, match="window"):
        clf.predict(r.signal[:1000], r.fs, r.shaft_hz, r.rig)  # 3000 samples needed
    with pytest.raises(ValueError, match="bearing"):
        clf.predict(r.signal, r.fs, r.shaft_hz, "mfpt")  # not trained for that geometry
    other = replace(sim.load_rig("cwru_6205_de").case.bearing, n_balls=10)
    with pytest.raises(ValueError, match="bearing"):
        clf.predict(r.signal, r.fs, r.shaft_hz, other)
    with pytest.raises(ValueError, match="fs"):
        clf.predict(r.signal, 8000.0, r.shaft_hz, r.rig)  # trained at 12 kHz only
    with pytest.raises(ValueError, match="shaft_hz"):
        clf.predict(r.signal, r.fs, 2 * r.shaft_hz, r.rig)
    banded = RigClassifier(window=0.25, band=(1000.0, 5500.0))
    with pytest.raises(ValueError, match="fs = 10000 Hz is too low for the band"):
        banded.features(r.signal, 10000.0, r.shaft_hz, r.rig)
    with pytest.raises(ValueError, match="model"):
        RigClassifier(model="svm")


@pytest.mark.skipif(not CHECKPOINT.is_file(), reason="no committed checkpoint")
def test_committed_checkpoint_records_its_inputs():
    clf = RigClassifier.load(CHECKPOINT)
    meta = clf.meta()
    assert set(meta["bearings"]) == {"cwru_6205_de", "mfpt"}
    assert meta["fs_range_hz"][0] <= 12000 and meta["fs_range_hz"][1] >= 48828
    assert meta["features"] == feature_names(meta["harmonics"])
    r = rr.generate_record("mfpt", "healthy", 3, 0, duration=1.0)
    assert clf.predict(r.signal, r.fs, r.shaft_hz, "mfpt").shape == (int(1.0 // clf.window),)
    with pytest.raises(ValueError, match="fs"):
        clf.predict(r.signal, 4000.0, r.shaft_hz, "mfpt")


def test_class_weights_decide_and_survive_the_checkpoint(tiny, tmp_path):
    clf, test = tiny
    proba = np.array([[0.30, 0.70, 0.0, 0.0],   # healthy wins with weight 3 (0.9 > 0.7)
                      [0.20, 0.80, 0.0, 0.0],   # 0.6 < 0.8: stays inner
                      [0.25, 0.0, 0.75, 0.0]])  # 0.75 = 0.75: the tie goes to healthy
    assert clf.decide(proba).tolist() == [1, 1, 2]
    weighted = RigClassifier(model="logistic", window=0.25, class_weights=[3, 1, 1, 1])
    assert weighted.decide(proba).tolist() == [0, 1, 0]
    weighted.estimator_, weighted.inputs_ = clf.estimator_, clf.inputs_
    back = RigClassifier.load(weighted.save(tmp_path / "w.npz"))
    assert back.class_weights.tolist() == [3, 1, 1, 1]
    r = test[0]
    p = clf.predict_proba(r.signal, r.fs, r.shaft_hz, r.rig)
    expected = [CLASSES[i] for i in (p * [3, 1, 1, 1]).argmax(axis=1)]
    assert back.predict(r.signal, r.fs, r.shaft_hz, r.rig).tolist() == expected
    for bad in ([1, 1, 1], [0, 1, 1, 1], [np.inf, 1, 1, 1]):
        with pytest.raises(ValueError, match="class_weights"):
            RigClassifier(class_weights=bad)


def test_the_healthy_weight_is_the_smallest_that_meets_the_false_alarm_budget():
    from tests.conftest import load_benchmark

    rig_real = load_benchmark("rig_real")
    # Ten healthy windows of one rig, each needing weight p_other / p_healthy to be
    # called healthy: 1/9, 1, 3, 7, 15, 31, ... ; three fault windows beside them.
    ratios = np.array([1 / 9, 0.5, 1.5, 3.5, 7.5, 15.5, 31.5, 63.5, 127.5, 1e9])
    p_h = 1 / (1 + ratios)
    proba = np.column_stack([p_h, 1 - p_h, np.zeros(10), np.zeros(10)])
    proba = np.vstack([proba, [[0.1, 0.9, 0, 0]] * 3])
    truth = np.array([0] * 10 + [1] * 3)
    rigs = np.array(["a"] * 13)
    # 90 % of 10 windows: 9 must be healthy: the ninth needs 127.5, so 128 (2 ** 7).
    assert rig_real.healthy_weight(proba, truth, rigs, 0.1) == (128.0, True)
    assert rig_real.healthy_weight(proba, truth, rigs, 0.5) == (8.0, True)
    assert rig_real.healthy_weight(proba, truth, rigs, None) == (1.0, True)
    # The last window needs 1e9, past the largest weight: the budget 0 is missed.
    assert rig_real.healthy_weight(proba, truth, rigs, 0.0) == (2.0 ** 20, False)
    # Every rig must meet it: a second rig whose healthy window needs 1e9 misses it.
    two = np.vstack([proba, [[1e-9, 1 - 1e-9, 0, 0]]])
    assert rig_real.healthy_weight(two, np.append(truth, 0), np.append(rigs, "b"), 0.1)[1] \
        is False
