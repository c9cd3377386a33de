"""sim.analysis.angular_resample's anti-aliasing, against analytic references."""

import numpy as np
import pytest
import scipy.integrate
import scipy.signal

from sim.analysis import ANTI_ALIAS_FRACTION, angular_resample

FS = 5120.0                    # [Hz], the datasets' rate
N = 8192
SPR = 1024
REV_PER_S = 1.5625             # the slowest benchmark carrier: 1600 angle samples per second
SPEED = np.full(N, 2 * np.pi * REV_PER_S)
ANGLE_FS = SPR * REV_PER_S     # [samples/s]
CUTOFF = ANTI_ALIAS_FRACTION * ANGLE_FS / 2


def tone_amplitude(y, order):
    """Amplitude of the line at ``order`` in an angle-domain record (flat-top window)."""
    f, p = scipy.signal.periodogram(y, fs=SPR, window="flattop", scaling="spectrum")
    k = np.argmin(np.abs(f - order))
    return np.sqrt(2 * p[k - 2:k + 3].max())


def tone(frequency):
    return np.sin(2 * np.pi * frequency * np.arange(N) / FS)


def test_a_line_below_the_cutoff_keeps_its_amplitude():
    frequency = 100.0            # [Hz]: order 64
    _, y = angular_resample(tone(frequency), SPEED, FS, SPR)
    assert tone_amplitude(y, frequency / REV_PER_S) == pytest.approx(1.0, abs=0.01)


def test_a_line_above_the_angle_nyquist_no_longer_folds_back():
    frequency = 1000.0           # [Hz]: order 640, above the 512 the angle sampling holds
    folded = (ANGLE_FS - frequency) / REV_PER_S    # where it folds: order 384
    _, aliased = angular_resample(tone(frequency), SPEED, FS, SPR, anti_alias=False)
    _, filtered = angular_resample(tone(frequency), SPEED, FS, SPR)
    assert tone_amplitude(aliased, folded) > 0.5
    # Butterworth order 8, forwards and backwards: |H|^2 = 1 / (1 + (f / fc)^16).
    expected = 1 / (1 + (frequency / CUTOFF) ** 16)
    assert tone_amplitude(filtered, folded) < 3 * expected < 3e-3


def test_white_noise_keeps_its_density_instead_of_folding():
    rng = np.random.default_rng(1)
    x = rng.standard_normal((16, N))
    y = np.array([angular_resample(row, SPEED, FS, SPR)[1] for row in x])
    core = y[:, 200:-200]        # clear of the filter's end transients
    # Unit-variance white noise at FS has a density of 1 / (FS / 2) per Hz; the output keeps
    # what the zero-phase filter passes, int |H(f)|^4 df with the analytic Butterworth |H|^2.
    passed, _ = scipy.integrate.quad(lambda u: (1 + u ** 16) ** -2, 0, np.inf)
    assert np.var(core) == pytest.approx(CUTOFF * passed / (FS / 2), rel=0.03)
    # Without the filter, almost all of the variance folds into the 0..800 Hz kept.
    raw = np.array([angular_resample(row, SPEED, FS, SPR, anti_alias=False)[1] for row in x])
    assert np.var(raw) > 3 * np.var(core)


def test_nothing_is_filtered_where_the_angle_sampling_is_faster_than_fs():
    x = np.random.default_rng(2).standard_normal(N)
    fast = 8192
    np.testing.assert_array_equal(angular_resample(x, SPEED, FS, fast)[1],
                                  angular_resample(x, SPEED, FS, fast, anti_alias=False)[1])
