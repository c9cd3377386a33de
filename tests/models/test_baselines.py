"""Coherence and envelope baselines: the coherence arithmetic, and better than chance."""

import numpy as np
import pytest

from datasets.store import load_arrays
from models.base import Records, best_threshold
from models.coherence import CoherenceDiagnoser
from models.envelope import EnvelopeDiagnoser
from models.metrics import evaluate
from sim import analysis


def test_coherence_of_a_signal_with_itself_and_with_independent_noise():
    rng = np.random.default_rng(0)
    x = rng.standard_normal(2 ** 15)
    _, c_self = analysis.coherence(x, x, 1000.0, nperseg=256)
    np.testing.assert_allclose(c_self, 1.0, atol=1e-12)
    _, c_noise = analysis.coherence(x, rng.standard_normal(x.size), 1000.0, nperseg=256)
    # Welch with 50 % overlap: about 255 averages, so the bias is ~1/255.
    assert c_noise.mean() < 0.02


def test_contributions_follow_a_known_mixing():
    # d = s1 + 0.3 s2 with s1, s2 independent: C(s1, d) = 1/1.09, C(s2, d) = 0.09/1.09.
    rng = np.random.default_rng(1)
    n = 2 ** 15
    healthy = 13.0 + 0.01 * np.sin(np.arange(n) / 7)
    s1, s2 = rng.standard_normal(n), rng.standard_normal(n)
    shares, gamma = analysis.fault_contributions(healthy + s1 + 0.3 * s2,
                                                 [healthy + s1, healthy + s2], healthy,
                                                 1000.0, nperseg=256)
    np.testing.assert_allclose(gamma, [1 / 1.09, 0.09 / 1.09], atol=0.02)
    assert shares[0] > 0.85 and shares.sum() == pytest.approx(1.0)


@pytest.mark.parametrize("build", ["coherence", "envelope"])
def test_each_baseline_beats_chance(build, single_fault_dataset):
    data = load_arrays(single_fault_dataset)
    n = len(data["index"])
    rows = np.random.default_rng(0).permutation(n)
    train, test = rows[: n // 2], rows[n // 2:]
    case = data["base_case"]
    diagnoser = (CoherenceDiagnoser(case, nperseg=512) if build == "coherence"
                 else EnvelopeDiagnoser(case))
    diagnoser.fit(Records.from_arrays(data, train), {"kinds": data["kinds"][train]})
    result = evaluate(diagnoser.predict(Records.from_arrays(data, test)),
                      data["kinds"][test])
    # Chance: always answering the most common class of the training split.
    classes, counts = np.unique(data["class_id"][train], return_counts=True)
    majority = classes[np.argmax(counts)]
    chance = float(np.mean(data["class_id"][test] == majority))
    # measured: coherence 0.59, envelope 0.53, against 0.25 for chance
    assert result["exact_match"] >= 2 * chance, (result, chance)
    assert result["macro_f1"] > 0.5


def test_bad_input_raises(single_fault_dataset):
    data = load_arrays(single_fault_dataset, rows=[0, 1, 2])
    case = data["base_case"]
    with pytest.raises(ValueError, match="operating condition"):
        CoherenceDiagnoser(case).coherences(Records(data["signals"], data["fs"]))
    with pytest.raises(ValueError, match="samples"):
        CoherenceDiagnoser(case).coherences(
            Records(data["signals"][:, :1000], data["fs"], data["operating"]))
    with pytest.raises(ValueError, match="Hz"):
        CoherenceDiagnoser(case).coherences(
            Records(data["signals"], 2 * data["fs"], data["operating"]))
    with pytest.raises(ValueError, match="operating has shape"):
        Records(data["signals"], data["fs"], data["operating"][:2])
    with pytest.raises(ValueError, match="equal shapes"):
        analysis.coherence(np.ones(100), np.ones(99), 1000.0)
    with pytest.raises(ValueError, match="fs"):
        analysis.coherence(np.ones(100), np.ones(100), -1.0)


def test_the_f1_and_the_accuracy_best_thresholds():
    # F1: accepting from 0.2 (P 2/4, R 1) ties accepting 0.9 alone (P 1, R 1/2) at 2/3, the
    # first (lowest) wins; accuracy: 0.9 alone is right on 4 of 5 records, from 0.2 on 3.
    scores, truth = np.array([0.1, 0.2, 0.3, 0.4, 0.9]), np.array([0, 1, 0, 0, 1])
    assert best_threshold(scores, truth) == pytest.approx(0.15)
    assert best_threshold(scores, truth, "accuracy") == pytest.approx(0.65)
    # A kind read not at all, present in a quarter of the records: F1 calls it present
    # nearly everywhere (F1 0.4 against 0 for none), accuracy nowhere (0.75 against 0.25).
    rng = np.random.default_rng(0)
    scores, truth = rng.random(4000), rng.random(4000) < 0.25
    assert np.mean(scores > best_threshold(scores, truth)) > 0.9
    assert np.mean(scores > best_threshold(scores, truth, "accuracy")) < 0.02
    with pytest.raises(ValueError, match="accepted one of"):
        best_threshold(scores, truth, "auroc")
    with pytest.raises(ValueError, match="threshold criterion 'auroc'"):
        EnvelopeDiagnoser(None, threshold="auroc")
