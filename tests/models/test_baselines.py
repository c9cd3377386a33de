"""Coherence and envelope baselines: the coherence arithmetic, and better than chance."""

from dataclasses import replace

import numpy as np
import pytest

import sim
from datasets.store import load_arrays
from models.base import Records, best_threshold
from models.classical.coherence import CoherenceDiagnoser
from models.classical.envelope import EnvelopeDiagnoser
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


def test_the_signatures_span_the_waviness_orders_the_ball_s_even_ones():
    from models.classical.coherence import DATASET_ORDERS, signature_faults

    kinds = [kind for kind, _ in signature_faults()]
    assert kinds == list(sim.FAULT_KINDS)  # the seed paper's: one signature a kind
    spanned = signature_faults(DATASET_ORDERS)
    orders = {k: [spec["order"] for kind, spec in spanned if kind == k]
              for k in ("distributed_inner", "distributed_outer", "distributed_ball")}
    assert orders == {"distributed_inner": list(range(6, 13)),
                      "distributed_outer": list(range(6, 13)),
                      "distributed_ball": [6, 8, 10, 12]}
    assert len(spanned) == 7 + 7 + 4 + 3
    with pytest.raises(ValueError, match="distributed_ball needs an even order"):
        CoherenceDiagnoser(sim.Case(), orders=[7, 9])


@pytest.fixture(scope="module")
def short_case():
    case = sim.Case()
    return replace(case, signal=replace(case.signal, duration=0.8, settle_time=0.3))


def test_a_signature_of_the_record_s_own_order_is_found(short_case):
    record = sim.simulate(short_case.with_faults(
        sim.Fault("distributed_inner", order=11, amplitude=2e-6))).carrier_ias
    records = Records(record[None], short_case.signal.fs,
                      np.array([[short_case.operating.input_speed_rpm,
                                 short_case.operating.load_torque]]))
    k = sim.FAULT_KINDS.index("distributed_inner")
    alone = CoherenceDiagnoser(short_case, nperseg=256).coherences(records)[0]
    spanned = CoherenceDiagnoser(short_case, nperseg=256, orders=range(6, 13))
    gamma = spanned.coherences(records)[0]
    # measured: 1.000 against order 11's signature (the same fault, noise-free), 0.366
    # against order 8's alone, below the 0.441 and 0.404 of orders 7 and 9
    assert gamma[k] > 0.99 and alone[k] < 0.5
    assert gamma.argmax() == k

    # Against its own healthy reference equal to the model's, nothing changes; without
    # references the option is refused.
    healthy, _ = spanned.references(*records.operating[0])
    own = CoherenceDiagnoser(short_case, nperseg=256, references=spanned.references,
                             record_references=True)
    with_refs = Records(records.signals, records.fs, records.operating, healthy[None])
    np.testing.assert_allclose(own.coherences(with_refs)[0], gamma, rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="Records.references is None"):
        own.coherences(records)


def test_the_envelope_baseline_refuses_records_too_short_to_resolve_a_family():
    """At 600 rpm the planet bearing's outer-race line is near 10 Hz: a 0.4 s record's
    2.5 Hz bins leave its background window (half the line, the line's bin and one
    beside it left out) empty, so the level would be NaN; refused by name instead, and
    a record of 2 s at the same speed is read."""
    rng = np.random.default_rng(0)
    fs, carrier = 5120.0, 9.88  # [Hz], [rad/s]: a carrier at 600 rpm input
    kinds = np.zeros((4, 6), bool)
    kinds[[1, 3], 1] = True
    for seconds, refused in ((0.4, True), (2.0, False)):
        signals = carrier + 1e-3 * rng.standard_normal((4, int(seconds * fs)))
        records = Records(signals, fs, np.tile([600.0, 100.0], (4, 1)))
        envelope = EnvelopeDiagnoser(sim.Case())
        if refused:
            with pytest.raises(ValueError, match=r"record 0's outer family \(line at 9.9\d Hz\)"
                                                 r" has no background bin at the spectrum's "
                                                 r"2.5 Hz resolution \(records of 0.4 s\)"):
                envelope.fit(records, {"kinds": kinds})
        else:
            scores = envelope.fit(records, {"kinds": kinds}).predict(records).scores
            assert np.isfinite(scores).all()
