"""A store of per-record readings (models.classical.row_store): a run over records another
run has read gets their rows from disk, bit for bit what computing them gives, and
computes only the records it has not seen; other settings, other samples and other code
never share a row."""

from dataclasses import replace

import numpy as np
import pytest

import sim
from models.base import Records
from models.classical import row_store
from models.classical.coherence import CoherenceDiagnoser
from models.classical.row_store import RowStore, row_digests
from models.classical.spectrum_trees import SpectrumTreeDiagnoser
from models.classical.trees import TreeDiagnoser


def _records(n, seed=0, length=4096, fs=2560.0):
    rng = np.random.default_rng(seed)
    t = np.arange(length) / fs
    signals = 20.0 + 1e-3 * np.sin(2 * np.pi * rng.uniform(20, 60, (n, 1)) * t) \
        + 1e-4 * rng.standard_normal((n, length))
    references = 20.0 + 1e-4 * rng.standard_normal((n, length))
    return Records(signals, fs, np.tile([1000.0, 300.0], (n, 1)), references)


def test_rows_are_computed_once_and_read_back_bit_for_bit(tmp_path):
    store = RowStore(tmp_path)
    records = _records(6)
    calls = []

    def compute(some):
        calls.append(len(some))
        return some.signals[:, :5] * 2.0 + some.references[:, :5], {"names": list("abcde")}

    want = records.signals[:, :5] * 2.0 + records.references[:, :5]
    rows, meta = store.read("s", records.subset(np.arange(4)), compute)
    np.testing.assert_array_equal(rows, want[:4])
    # a second run over other records that share two with the first: those two read back
    rows, meta = store.read("s", records.subset(np.array([5, 2, 3, 4])), compute)
    assert calls == [4, 2] and meta == {"names": list("abcde")}
    np.testing.assert_array_equal(rows, want[[5, 2, 3, 4]])
    rows, _ = store.read("s", records, compute)  # every row stored now
    assert calls == [4, 2]
    np.testing.assert_array_equal(rows, want)
    # other settings never read these rows
    store.read("other", records.subset(np.arange(2)), compute)
    assert calls == [4, 2, 2]
    assert not list(tmp_path.rglob("*.tmp"))  # every write finished by its rename


def test_a_row_is_named_by_everything_a_reading_reads():
    records = _records(2)
    keys = row_digests(records)
    assert keys[0] != keys[1] and len(set(keys)) == 2
    assert row_digests(records) == keys  # deterministic
    noisier = Records(records.signals + 1e-9, records.fs, records.operating,
                      records.references)
    other_reference = Records(records.signals, records.fs, records.operating,
                              records.references + 1e-9)
    other_condition = Records(records.signals, records.fs, records.operating + 1.0,
                              records.references)
    other_rate = Records(records.signals, 2 * records.fs, records.operating,
                         records.references)
    for other in (noisier, other_reference, other_condition, other_rate):
        assert not set(row_digests(other)) & set(keys)


def test_a_change_of_the_code_starts_a_new_folder(tmp_path, monkeypatch):
    store = RowStore(tmp_path)
    records = _records(2)
    calls = []

    def compute(some):
        calls.append(len(some))
        return some.signals[:, :3], {}

    store.read("s", records, compute)
    monkeypatch.setattr(row_store, "code_digest", lambda: "another version")
    store.read("s", records, compute)
    assert calls == [2, 2]
    assert len([p for p in tmp_path.iterdir() if p.is_dir()]) == 2


@pytest.mark.parametrize("make", [
    lambda case: TreeDiagnoser(case, reference=True, slip=0.02, orders=range(6, 13),
                               scalars=True),
    lambda case: SpectrumTreeDiagnoser(case)])
def test_the_trees_features_from_the_store_are_those_computed(tmp_path, make):
    case = sim.Case()
    records = _records(5, seed=3)
    computing = make(case)
    plain, names = computing.features(records), computing.feature_names_
    first, second = make(case), make(case)
    first.row_store = RowStore(tmp_path)
    second.row_store = RowStore(tmp_path)
    np.testing.assert_array_equal(first.features(records.subset(np.arange(3))), plain[:3])
    x = second.features(records)  # three rows read back, two computed
    np.testing.assert_array_equal(x, plain)
    assert first.feature_names_ == second.feature_names_ == names
    assert len(list(tmp_path.rglob("*.npy"))) == 5
    third = make(case)
    third.row_store = RowStore(tmp_path)
    np.testing.assert_array_equal(third.features(records), plain)  # every row read back
    assert third.feature_names_ == names


def test_the_coherences_from_the_store_are_those_computed(tmp_path):
    case = sim.Case()
    case = replace(case, signal=replace(case.signal, duration=0.8, settle_time=0.3))
    x = sim.simulate(case.with_faults(sim.Fault("distributed_inner", order=11,
                                                amplitude=2e-6))).carrier_ias
    op = [case.operating.input_speed_rpm, case.operating.load_torque]
    rng = np.random.default_rng(4)
    signals = x + 1e-4 * rng.standard_normal((3, x.size))
    records = Records(signals, case.signal.fs, np.tile(op, (3, 1)))
    plain = CoherenceDiagnoser(case, nperseg=256).coherences(records)
    stored = CoherenceDiagnoser(case, nperseg=256)
    stored.row_store = RowStore(tmp_path)
    np.testing.assert_array_equal(stored.coherences(records.subset(np.array([1]))),
                                  plain[[1]])
    again = CoherenceDiagnoser(case, nperseg=256)
    again.row_store = RowStore(tmp_path)
    np.testing.assert_array_equal(again.coherences(records), plain)
    assert len(list(tmp_path.rglob("*.npy"))) == 3
    # another setting, its own rows; a caller's own references are never stored
    wider = CoherenceDiagnoser(case, nperseg=128)
    wider.row_store = RowStore(tmp_path)
    assert not np.array_equal(wider.coherences(records), plain)
    own = CoherenceDiagnoser(case, nperseg=256, references=again.references)
    own.row_store = RowStore(tmp_path)
    np.testing.assert_array_equal(own.coherences(records), plain)
    assert len(list(tmp_path.rglob("*.npy"))) == 6
    with pytest.raises(ValueError, match="operating condition"):
        again.coherences(Records(signals, case.signal.fs))
