"""The gradient-boosted-tree baseline: its fit / predict face, better than chance, references."""

import numpy as np
import pytest

from datasets.store import load_arrays
from models.base import Records
from models.classical.trees import TreeDiagnoser, record_features
from models.metrics import evaluate

# Small trees on the tiny set, so that the face tests cost little.
SMALL = {"max_iter": 30, "min_samples_leaf": 3}


@pytest.fixture(scope="module")
def data(single_fault_dataset):
    """The shared 64 simulated records, with each record's healthy reference.

    The fixture is the ideal model on the nominal gearbox (units=0) and fixed
    conditions, so a record's healthy reference, what ``dataset.reference=true``
    stores (the healthy gearbox at the record's condition), is the healthy
    record at its condition bit for bit (checked: every healthy record of one
    condition is the same).
    """
    arrays = load_arrays(single_fault_dataset)
    healthy = np.flatnonzero(arrays["class_id"] == 0)
    refs = []
    for op in arrays["operating"]:
        same = healthy[np.all(arrays["operating"][healthy] == op, axis=1)]
        assert same.size and all(np.array_equal(arrays["signals"][i],
                                                arrays["signals"][same[0]]) for i in same)
        refs.append(arrays["signals"][same[0]])
    arrays["references"] = np.stack(refs)
    return arrays


@pytest.fixture(scope="module")
def independent(data):
    """The records and their references, each with a sensor's white noise of its own
    stream at 40 dB on the reference's fluctuation power (as ``benchmarks/diagnosis.py``
    gives a reference noise of its own): no healthy record is its reference bit for bit,
    the case the benchmark's guard refuses (:func:`datasets.splits.refuse_shared_references`)."""
    from datasets.features import add_noise
    from datasets.splits import refuse_shared_references

    refs = data["references"]
    power = np.mean((refs - refs.mean(axis=1, keepdims=True)) ** 2, axis=1)
    out = dict(data)
    for key, stream in (("signals", ()), ("references", (1,))):
        out[key] = np.stack([add_noise(x, 40.0, np.random.default_rng([0, i, *stream]), p)
                             for i, (x, p) in enumerate(zip(data[key], power, strict=True))])
    refuse_shared_references(out["references"], out["signals"])
    return out


def halves(data, seed=0):
    rows = np.random.default_rng(seed).permutation(len(data["index"]))
    return rows[: rows.size // 2], rows[rows.size // 2:]


@pytest.mark.parametrize(("reference", "records"), [(False, "data"), (True, "independent")])
def test_the_trees_beat_chance(request, reference, records):
    data = request.getfixturevalue(records)  # with a reference: one that is no copy
    train, test = halves(data)
    diagnoser = TreeDiagnoser(data["base_case"], reference=reference)
    diagnoser.fit(Records.from_arrays(data, train), {"kinds": data["kinds"][train]})
    result = evaluate(diagnoser.predict(Records.from_arrays(data, test)), data["kinds"][test])
    # Chance: always answering the most common class of the training split (here 5 of
    # the 32 test records). A diagnoser blind to the signals is right on a record with at
    # most that probability; 16 or more of 32 has a binomial tail below 1e-5.
    classes, counts = np.unique(data["class_id"][train], return_counts=True)
    chance = float(np.mean(data["class_id"][test] == classes[np.argmax(counts)]))
    # measured: 0.56 without the reference (0.50 to 0.78 over four splits, chance 0.06 to
    # 0.25), 0.50 with the independent references (0.47 to 0.50 over three noise seeds),
    # against 0.16 for chance
    assert result["exact_match"] >= max(2 * chance, chance + 0.25), (result, chance)


def test_the_fit_predict_face(data):
    rng = np.random.default_rng(1)
    rows = rng.permutation(len(data["index"]))[:40]
    train, test = rows[:28], rows[28:]
    # Labels with compounds and contribution shares, so every path is taken (the
    # records need not hold them: this is the face, not the skill).
    kinds = (rng.random((28, 6)) < 0.4).astype(np.int8)
    kinds[:4] = 0
    shares = np.where(kinds, rng.random((28, 6)) + 0.1, 0.0)
    shares = shares / np.maximum(shares.sum(axis=1, keepdims=True), 1e-12)
    labels = {"kinds": kinds, "contributions": shares}
    records = Records.from_arrays(data, train)
    fitted = TreeDiagnoser(data["base_case"], **SMALL).fit(records, labels)
    assert any(r is not None for r in fitted.regressors_)  # compounds: shares learned
    diagnosis = fitted.predict(Records.from_arrays(data, test))
    for field in (diagnosis.kinds, diagnosis.scores, diagnosis.contributions):
        assert field.shape == (12, 6)
    assert diagnosis.kinds.dtype == bool
    assert np.all((diagnosis.scores >= 0) & (diagnosis.scores <= 1))
    np.testing.assert_array_equal(diagnosis.kinds, diagnosis.scores > fitted.thresholds_)
    c = diagnosis.contributions
    assert np.all(c[~diagnosis.kinds] == 0) and np.all(c >= 0)
    any_present = diagnosis.kinds.any(axis=1)
    np.testing.assert_allclose(c[any_present].sum(axis=1), 1.0)
    assert len(fitted.feature_names_) == 2 * 86  # the record's, and their changes
    again = TreeDiagnoser(data["base_case"], **SMALL).fit(records, labels)
    repeat = again.predict(Records.from_arrays(data, test))
    for a, b in zip((diagnosis.kinds, diagnosis.scores, diagnosis.contributions),
                    (repeat.kinds, repeat.scores, repeat.contributions), strict=True):
        np.testing.assert_array_equal(a, b)  # the same random_state, the same answer


@pytest.mark.slow  # ~12 s: fits every point of the grid
def test_tune_picks_by_validation_exact_match(data):
    train, val = halves(data, seed=2)
    records, labels = Records.from_arrays(data, train), {"kinds": data["kinds"][train]}
    val_records, val_labels = Records.from_arrays(data, val), {"kinds": data["kinds"][val]}
    grid = {"max_iter": (10, 40)}
    tuned = TreeDiagnoser(data["base_case"], reference=False, min_samples_leaf=5).tune(
        records, labels, val_records, val_labels, grid=grid)
    assert [t["params"] for t in tuned.tuning_] == [{"max_iter": 10}, {"max_iter": 40}]
    best = max(t["exact_match"] for t in tuned.tuning_)
    assert tuned.best_params_ == next(t["params"] for t in tuned.tuning_
                                      if t["exact_match"] == best)
    assert tuned.max_iter == tuned.best_params_["max_iter"]
    # Left fitted on the training split with the chosen hyperparameters.
    plain = TreeDiagnoser(data["base_case"], reference=False, min_samples_leaf=5,
                          **tuned.best_params_).fit(records, labels)
    np.testing.assert_array_equal(tuned.predict(val_records).scores,
                                  plain.predict(val_records).scores)
    assert evaluate(tuned.predict(val_records), val_labels["kinds"])["exact_match"] == best
    with pytest.raises(ValueError, match="keys among"):
        TreeDiagnoser(data["base_case"]).tune(records, labels, val_records, val_labels,
                                              grid={"depth": (3,)})


def test_a_healthy_record_against_its_reference_changes_nothing(data):
    healthy = int(np.flatnonzero(data["class_id"] == 0)[0])
    faulty = int(np.flatnonzero(data["kinds"][:, 3])[0])  # a localized inner-race fault
    records = Records.from_arrays(data, [healthy, faulty])
    diagnoser = TreeDiagnoser(data["base_case"])
    x = diagnoser.features(records)
    alone, _ = record_features(records, data["base_case"])
    change = x[:, alone.shape[1]:]
    np.testing.assert_array_equal(x[:, : alone.shape[1]], alone)
    assert all(name.startswith("change of ") for name in
               diagnoser.feature_names_[alone.shape[1]:])
    np.testing.assert_allclose(change[0], 0.0, atol=1e-9)
    assert np.abs(change[1]).max() > 3.0  # a fault moves its lines by several dB


def test_a_missing_or_bad_reference_is_refused(data):
    rows = [0, 1, 2]
    bare = Records(data["signals"][rows], data["fs"], data["operating"][rows])
    labels = {"kinds": data["kinds"][rows]}
    with pytest.raises(ValueError, match=r"needs records\.references.*references=True.*"
                                         r"reference=False"):
        TreeDiagnoser(data["base_case"]).fit(bare, labels)
    TreeDiagnoser(data["base_case"], reference=False, **SMALL).fit(bare, labels)
    with pytest.raises(ValueError, match="references has shape"):
        Records(data["signals"][rows], data["fs"], references=data["references"][:2])
    bad = data["references"][rows].copy()
    bad[0, 5] = np.nan
    with pytest.raises(ValueError, match="references holds non-finite"):
        Records(data["signals"][rows], data["fs"], references=bad)
    with pytest.raises(ValueError, match="folds"):
        TreeDiagnoser(data["base_case"], reference=False, folds=1).fit(bare, labels)


def test_records_keep_their_references(data):
    records = Records.from_arrays(data, [4, 2, 7])
    np.testing.assert_array_equal(records.references, data["references"][[4, 2, 7]])
    np.testing.assert_array_equal(records.subset([2, 0]).references,
                                  data["references"][[7, 4]])
    without = {k: v for k, v in data.items() if k != "references"}
    assert Records.from_arrays(without, [0, 1]).references is None
    assert Records(data["signals"][:2], data["fs"]).subset([1]).references is None


def test_the_envelope_baseline_reads_each_record_against_its_reference(independent):
    """EnvelopeDiagnoser(reference=True): each kind's summaries beside their change from
    the record's reference (a healthy record's change is the sensor noise only), and it
    still beats chance; records without references are refused."""
    from models.classical.envelope import EnvelopeDiagnoser

    data = independent
    train, test = halves(data)
    plain = EnvelopeDiagnoser(data["base_case"], threshold="accuracy")
    against = EnvelopeDiagnoser(data["base_case"], threshold="accuracy", reference=True)
    records = Records.from_arrays(data, test)
    alone, _ = plain._features(records)
    both, _ = against._features(records)
    for a, b in zip(alone, both, strict=True):
        assert b.shape[1] == 2 * a.shape[1]
        np.testing.assert_array_equal(b[:, :a.shape[1]], a)
    against.fit(Records.from_arrays(data, train), {"kinds": data["kinds"][train]})
    result = evaluate(against.predict(records), data["kinds"][test])
    classes, counts = np.unique(data["class_id"][train], return_counts=True)
    chance = float(np.mean(data["class_id"][test] == classes[np.argmax(counts)]))
    assert result["exact_match"] > chance + 0.1, (result, chance)
    with pytest.raises(ValueError, match=r"reference=True\) needs records.references"):
        against.predict(Records(records.signals, records.fs, records.operating, None))
