"""Several healthy runs of a record's unit as its reference (issue 39): which runs, their
averaged spectrum, and the shapes the preprocessing accepts."""

import numpy as np
import pytest

from datasets.features import record_power
from datasets.healthy_reference import (
    StoredReference,
    absolute_log_spectrum,
    mean_absolute_log_spectrum,
    reference_runs,
)
from datasets.preprocess import Preprocessor

UNITS = np.array([1, 1, 1, 2, 2, 1, 3])
CONDITIONS = np.array([[600, 100], [600, 100], [600, 100], [600, 100], [600, 100],
                       [800, 100], [600, 100]])


def test_each_record_takes_itself_then_the_next_of_its_unit_and_condition():
    runs = reference_runs(UNITS, CONDITIONS, 3)
    np.testing.assert_array_equal(runs, [[0, 1, 2], [1, 2, 0], [2, 0, 1], [3, 4, 3],
                                         [4, 3, 4], [5, 5, 5], [6, 6, 6]])
    for i, row in enumerate(runs):  # never another unit's or condition's run
        assert np.all(UNITS[row] == UNITS[i]) and np.all(CONDITIONS[row] == CONDITIONS[i])
    np.testing.assert_array_equal(reference_runs(UNITS, CONDITIONS, 1)[:, 0], np.arange(7))
    # a healthy run read as a record is never among its reference's runs
    some = reference_runs(UNITS, CONDITIONS, 2, rows=[1, 3], exclude=[0, 4])
    np.testing.assert_array_equal(some, [[1, 2], [3, 3]])
    with pytest.raises(ValueError, match="no healthy run of its unit"):
        reference_runs(UNITS, CONDITIONS, 2, rows=[5], exclude=[5])
    with pytest.raises(ValueError, match="reference_runs = 0: accepted an integer >= 1"):
        reference_runs(UNITS, CONDITIONS, 0)


def test_the_averaged_spectrum_is_the_runs_mean_power_in_db():
    rng = np.random.default_rng(0)
    runs = rng.normal(size=(3, 1000)) * [[1.0], [2.0], [0.5]]
    spec = {"nfft": 1024, "bins": 200, "floor_db": -60.0}
    one = mean_absolute_log_spectrum(runs[0], **spec)
    np.testing.assert_array_equal(one, absolute_log_spectrum(runs[0], **spec))
    np.testing.assert_array_equal(mean_absolute_log_spectrum(runs[:1], **spec), one)
    powers = [record_power(x, 1024, 200)[0] for x in runs]
    mean = mean_absolute_log_spectrum(runs, **spec)
    np.testing.assert_allclose(10 ** (mean / 10), np.mean(powers, axis=0), rtol=1e-12)
    # the residual row of a record against them: its spectrum less the averaged one
    stored = StoredReference(spec, False, 1024)
    x = rng.normal(size=1000)
    rows = stored.rows(x, runs)
    absolute = absolute_log_spectrum(x, **spec)
    np.testing.assert_allclose(rows[1], np.clip((absolute - mean) / 60.0, -1, 1), atol=1e-6)


def test_the_preprocessing_takes_as_many_runs_as_it_averages():
    spec = {"nfft": 1024, "bins": 64, "floor_db": -60.0}
    stored = StoredReference(spec, False, 1024)
    pre = Preprocessor(fs=1000.0, record_spectrum=spec, healthy_reference=stored,
                       reference_runs=3, scalars=("log_rms_re_reference",))
    rng = np.random.default_rng(1)
    x, runs = 10 + rng.normal(size=800), 10 + rng.normal(size=(3, 800))
    prepared = pre.record(x, reference=runs)
    np.testing.assert_allclose(prepared.extras["record_spectrum"], stored.rows(x, runs))
    # the scalars (and the channel) read the record's own run, the first
    alone = pre.replace(reference_runs=1).record(x, reference=runs[0])
    np.testing.assert_array_equal(prepared.extras["scalars"], alone.extras["scalars"])
    for given in (runs[0], runs[:2]):
        with pytest.raises(ValueError, match=r"accepted \(3, m\), reference_runs healthy"):
            pre.record(x, reference=given)
    with pytest.raises(ValueError, match=r"accepted \(m,\), one healthy run"):
        pre.replace(reference_runs=1).record(x, reference=runs)
    with pytest.raises(ValueError, match="reference_runs = 2 averages stored healthy runs"):
        Preprocessor(fs=1000.0, reference_runs=2)


def test_the_benchmarks_noise_gives_the_first_run_what_one_reference_gets():
    from benchmarks.support.noise import noisy
    from models.base import Records

    rng = np.random.default_rng(2)
    signals = 10 + rng.normal(size=(4, 256))
    runs = 10 + rng.normal(size=(4, 3, 256))
    one = noisy(Records(signals, 1000.0, references=runs[:, 0]), 0.0, 7, np.arange(4))
    many = noisy(Records(signals, 1000.0, references=runs), 0.0, 7, np.arange(4))
    np.testing.assert_array_equal(many.signals, one.signals)
    np.testing.assert_array_equal(many.references[:, 0], one.references)
    added = many.references - runs
    assert not np.allclose(added[:, 1], added[:, 2])  # each run a noise of its own
    power = np.mean((signals - signals.mean(1, keepdims=True)) ** 2, axis=1)
    np.testing.assert_allclose(added.var(axis=2).mean(axis=1), power, rtol=0.15)
    with pytest.raises(ValueError, match=r"or \(4, k, 256\), k runs each"):
        Records(signals, 1000.0, references=runs[:, :, :100])
