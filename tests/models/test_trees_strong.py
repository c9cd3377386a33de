"""The trees at their strongest (issue 38): the waviness lines they read are where the
simulated waviness shows, a slip-tolerant line search, thresholds on folds of whole
units, and the records' units carried through."""

import numpy as np
import pytest
import scipy.signal

import sim
from models.base import Records
from models.classical.envelope import family_levels, line_windows
from models.classical.trees import TreeDiagnoser, waviness_lines

KINDS = {"inner": "distributed_inner", "outer": "distributed_outer",
         "ball": "distributed_ball"}
CASES = [("outer", n) for n in (7, 8, 9, 10, 11, 12)] + \
    [("ball", n) for n in (6, 8, 10, 12)] + [("inner", n) for n in (6, 7, 11, 12)]
LINE_FLOOR = 1e-11
"""[(rad/s)^2] Lines weaker than this are left out of the check: 35 dB under the healthy
bearing's own ball-pass line (~3e-8 at this condition), where only a waviness's mesh
sidebands and numerical dust remain."""


def _spectrum(faults):
    case = sim.Case(operating=sim.Operating(input_speed_rpm=1000.0, load_torque=300.0),
                    faults=faults, signal=sim.Signal(duration=4.0))
    x = sim.simulate(case).carrier_ias
    f, p = scipy.signal.periodogram(x - x.mean(), case.signal.fs, window="hann")
    return case, f, p


@pytest.fixture(scope="module")
def healthy():
    return _spectrum(())


@pytest.mark.parametrize(("part", "order"), CASES)
def test_a_waviness_s_strongest_new_line_is_one_of_its_derived_lines(healthy, part, order):
    """The ideal model with one waviness: between the speed loop's band (20 Hz) and half
    the mesh frequency (where the mesh's own sidebands begin), the strongest spectral
    peak the fault adds (10 dB or more over the healthy run at that bin) lies within one
    bin of a line :func:`waviness_lines` derives for that component and order."""
    case, f, p_healthy = healthy
    _, _, p = _spectrum((sim.Fault(KINDS[part], order=order, amplitude=2e-6),))
    freqs = sim.characteristic_frequencies(case.gearbox, case.bearing, case.operating)
    band = (f > 20.0) & (f < freqs.mesh / 2)
    peaks, _ = scipy.signal.find_peaks(np.where(band, p, 0.0))
    new = [i for i in peaks if p[i] > 10 * p_healthy[i] and p[i] > LINE_FLOOR]
    assert new, "the waviness adds no line in the band"  # every case here adds one
    top = max(new, key=lambda i: p[i])
    lines = np.asarray(waviness_lines(case, [order])[part][order]) * freqs.carrier
    # measured: within 0.11 Hz of a derived line (bins of 0.25 Hz) in every case
    assert np.min(np.abs(lines - f[top])) <= f[1] - f[0], (f[top], lines)


def test_waviness_lines_leave_the_ball_s_odd_orders_out(healthy):
    case = healthy[0]
    lines = waviness_lines(case, range(6, 13))
    assert sorted(lines["ball"]) == [6, 8, 10, 12]
    assert sorted(lines["inner"]) == sorted(lines["outer"]) == list(range(6, 13))


def test_a_slipping_line_is_found_by_the_slip_tolerant_search():
    """A line 1.5 % off its nominal frequency, as a slipping cage puts it: with a 2 %
    search it reads as the line on its frequency does (its peak within the Hann window's
    scalloping loss, 1.42 dB, of a line on a bin; its band's power within 5 %); with the
    +-1 bin search it is lost in the background."""
    fs, n = 2560.0, 8192
    t = np.arange(n) / fs
    rng = np.random.default_rng(0)
    noise = 1e-4 * rng.standard_normal(n)
    f0 = 40.0

    def read(shift, slip):
        x = 1e-2 * np.sin(2 * np.pi * 3 * f0 * (1 + shift) * t) + noise
        f, p = scipy.signal.periodogram(x, fs, window="hann")
        return family_levels(f, p, f0, 0.0, 3, slip)

    (on_levels, on_power), (off_levels, off_power) = read(0.0, 0.02), read(0.015, 0.02)
    assert abs(off_levels[2, 0] - on_levels[2, 0]) < 1.42
    assert off_power == pytest.approx(on_power, rel=0.05)
    lost, _ = read(0.015, 0.0)
    assert lost[2, 0] < on_levels[2, 0] - 30


def test_line_windows_read_as_line_level_and_background_level_one_at_a_time():
    """The vectorised windows give, centre by centre, the numbers of
    :func:`sim.analysis.line_level` (within ``max(1, slip f / df)`` bins) over
    :func:`sim.analysis.background_level` (that band and a bin beside it left out, the
    band with slip reaching at least twice as far): the same floats, so that the
    baselines' features of before stay bit for bit."""
    from sim import analysis

    rng = np.random.default_rng(3)
    df = 0.3125
    f = np.arange(4096) * df
    p = rng.random(f.size) ** 3
    centres = rng.uniform(5.0, f[-1] - 5.0, 40)
    for slip in (0.0, 0.02):
        level, power, bg = line_windows(f, p, centres, 8.0, slip)
        for c, lv, pw, b in zip(centres, level, power, bg, strict=True):
            bins = max(1, int(slip * c / df))
            reach = max(8.0, 2 * (bins + 1) * df) if slip else 8.0
            expected_bg = analysis.background_level(f, p, c, reach, bins + 1) + 1e-300
            line = analysis.line_level(f, p, c, bins)[0]
            assert b == expected_bg and lv == 10 * np.log10(line / expected_bg)
            band = np.abs(f - c) <= bins * df + 1e-12
            expected = (max(line - b, 0.0) if slip == 0
                        else np.maximum(p[band] - b, 0.0).sum())
            assert pw == pytest.approx(expected, rel=1e-14)
    with pytest.raises(ValueError, match="outside the spectrum"):
        line_windows(f, p, [f[-1] + 10.0], 8.0)


def test_records_carry_their_units():
    signals = np.ones((4, 128))
    records = Records(signals, 100.0, units=np.array([3, 3, 5, 7]))
    np.testing.assert_array_equal(records.subset([2, 0]).units, [5, 3])
    arrays = {"signals": signals, "fs": 100.0, "operating": np.ones((4, 2)),
              "unit": np.array([1, 2, 3, 4], np.int32)}
    np.testing.assert_array_equal(Records.from_arrays(arrays, [3, 1]).units, [4, 2])
    with pytest.raises(ValueError, match=r"units has shape \(3,\).*accepted \(4,\) integers"):
        Records(signals, 100.0, units=np.array([1, 2, 3]))
    with pytest.raises(ValueError, match="units has shape"):
        Records(signals, 100.0, units=np.array([1.0, 2, 3, 4]))


def test_thresholds_are_set_on_folds_of_whole_units(monkeypatch):
    """With the records' units, every out-of-fold score comes from a fit that saw none of
    that record's unit; without them, folds of records as before."""
    import sklearn.model_selection

    seen = []
    real = sklearn.model_selection.cross_val_predict

    def spy(model, x, y, cv, groups=None, method=None):
        seen.append((cv, groups))
        return real(model, x, y, cv=cv, groups=groups, method=method)

    monkeypatch.setattr(sklearn.model_selection, "cross_val_predict", spy)
    rng = np.random.default_rng(0)
    n = 60
    units = np.repeat(np.arange(10), 6)
    x = rng.standard_normal((n, 4))
    kinds = np.zeros((n, 6), np.int8)
    kinds[:, 0] = rng.random(n) < 0.5
    kinds[:, 1] = units % 2  # a kind that whole units carry
    trees = TreeDiagnoser(sim.Case(), reference=False, max_iter=5, min_samples_leaf=2)
    trees._fit_matrix(x, kinds.astype(bool), np.zeros((n, 6)), units)
    assert len(seen) == 2  # the two kinds with both classes
    for cv, groups in seen:
        assert isinstance(cv, sklearn.model_selection.StratifiedGroupKFold)
        np.testing.assert_array_equal(groups, units)
        for train, test in cv.split(x, kinds[:, 0], groups):
            assert not set(units[train]) & set(units[test])
    seen.clear()
    trees._fit_matrix(x, kinds.astype(bool), np.zeros((n, 6)), None)
    assert all(isinstance(cv, sklearn.model_selection.StratifiedKFold) and groups is None
               for cv, groups in seen)


def test_the_strong_settings_add_their_features_and_refuse_bad_values(healthy):
    case = healthy[0]
    rng = np.random.default_rng(1)
    signals = 50.0 + 1e-3 * rng.standard_normal((3, 4096))
    records = Records(signals, 2560.0, operating=np.tile([1000.0, 300.0], (3, 1)))
    plain = TreeDiagnoser(case, reference=False)
    strong = TreeDiagnoser(case, reference=False, slip=0.02, orders=range(6, 13),
                           scalars=True)
    assert plain.features(records).shape == (3, 86)
    x = strong.features(records)
    # 18 waviness groups (7 inner, 7 outer, 4 ball orders) x 3 spectra x 2, 3 scalars
    assert x.shape == (3, 86 + 108 + 3) and np.all(np.isfinite(x))
    assert strong.feature_names_[-1] == "load torque [N m]"
    np.testing.assert_array_equal(x[:, -1], 300.0)
    assert strong.min_line_hz == 4 * case.gearbox.speed_control_bandwidth
    for bad, match in (({"slip": 0.7}, "slip"), ({"orders": [0, 6]}, "orders"),
                       ({"min_line_hz": -1.0}, "min_line_hz")):
        with pytest.raises(ValueError, match=match):
            TreeDiagnoser(case, **bad)


def test_the_spectrum_trees_read_what_the_schema_2_1_cnn_reads(healthy):
    """SpectrumTreeDiagnoser's features are the rows data=benchmark_schema2_1's network
    reads of a record and its reference (angle domain, its record spectrum), pooled by
    their largest bin, and its defaults are that config's reading."""
    import os

    from hydra import compose, initialize_config_dir

    from datasets.features import angle_domain
    from datasets.healthy_reference import StoredReference
    from models.classical.spectrum_trees import SpectrumTreeDiagnoser

    with initialize_config_dir(config_dir=os.path.abspath("configs"), version_base=None):
        data = compose("train", overrides=["experiment=benchmark_schema2_1"]).data
    trees = SpectrumTreeDiagnoser(healthy[0])
    assert trees.record_spectrum == dict(data.record_spectrum)
    assert trees.samples_per_rev == data.samples_per_rev and data.order_domain
    rng = np.random.default_rng(2)
    t = np.arange(8192) / 2560.0
    signals = 20.0 + 1e-3 * np.sin(2 * np.pi * 31.0 * t) + 1e-4 * rng.standard_normal((2, t.size))
    references = 20.0 + 1e-4 * rng.standard_normal((2, t.size))
    records = Records(signals, 2560.0, np.tile([1000.0, 300.0], (2, 1)), references)
    x = trees.features(records)
    assert x.shape == (2, 2 * 1024 // 4 + 3) and len(trees.feature_names_) == x.shape[1]
    reading = StoredReference(dict(data.record_spectrum), True, data.samples_per_rev)
    rows = reading.rows(angle_domain(signals[1], 2560.0, 1024),
                        angle_domain(references[1], 2560.0, 1024))
    np.testing.assert_array_equal(x[1, :512], rows.reshape(2, 256, 4).max(axis=2).ravel())
    np.testing.assert_array_equal(x[1, -1], 300.0)
    alone = SpectrumTreeDiagnoser(healthy[0], reference=False, pool=1).features(records)
    assert alone.shape == (2, 1024 + 3)
    np.testing.assert_array_equal(alone[1, :1024], rows[0])
    with pytest.raises(ValueError, match="pool"):
        SpectrumTreeDiagnoser(healthy[0], pool=3)
    with pytest.raises(ValueError, match=r"needs records\.references"):
        trees.features(Records(signals, 2560.0))
