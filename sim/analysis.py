"""Signal analysis shared by the whole project, built on scipy.signal.

Functions follow scipy.signal's conventions: the sampling rate is ``fs=``
[Hz], the time axis is the last one, frequencies are returned first.
Everything in the project that needs a spectrum, an envelope, an order
spectrum or a coherence imports it from here.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.integrate
import scipy.interpolate
import scipy.signal


def _check(x, fs, name="x"):
    x = np.asarray(x, dtype=float)
    if x.ndim < 1 or x.shape[-1] < 8:
        raise ValueError(f"{name} has {x.shape[-1] if x.ndim else 0} samples: accepted >= 8")
    if not (np.isscalar(fs) and fs > 0):
        raise ValueError(f"fs = {fs!r}: accepted a sampling rate > 0 Hz")
    return x


def fluctuation(x):
    """The signal minus its mean (the vibratory part of an IAS)."""
    x = np.asarray(x, dtype=float)
    return x - x.mean(axis=-1, keepdims=True)


def power_spectrum(x, fs, *, window="hann", nfft=None):
    """Power spectrum of the fluctuation [units^2 per line] (scipy.signal.periodogram).

    Returns
    -------
    f : ndarray
        Frequencies [Hz].
    p : ndarray
        Power of each line (``scaling='spectrum'``): a sine of amplitude A
        gives a line of A^2 / 2.
    """
    x = _check(x, fs)
    return scipy.signal.periodogram(fluctuation(x), fs=fs, window=window, nfft=nfft,
                                    scaling="spectrum", detrend=False, axis=-1)


def envelope(x, fs, band=None, *, order=4):
    """Amplitude envelope |hilbert(x)|, after an optional band-pass [Hz, Hz]."""
    x = _check(x, fs)
    y = fluctuation(x)
    if band is not None:
        lo, hi = band
        if not (0 < lo < hi < fs / 2):
            raise ValueError(f"band = {band!r}: accepted 0 < low < high < fs/2 = {fs / 2} Hz")
        sos = scipy.signal.butter(order, [lo, hi], btype="bandpass", fs=fs, output="sos")
        y = scipy.signal.sosfiltfilt(sos, y, axis=-1)
    return np.abs(scipy.signal.hilbert(y, axis=-1))


def envelope_spectrum(x, fs, band=None, *, window="hann", nfft=None):
    """Power spectrum of the envelope (mean removed): f [Hz], power."""
    return power_spectrum(envelope(x, fs, band), fs, window=window, nfft=nfft)


def prewhiten(x):
    """Cepstral prewhitening: the signal with a flat amplitude spectrum, its phase kept.

    The mean is removed and every Fourier coefficient divided by its modulus,
    which zeroes the real cepstrum but at zero quefrency (Sawalhi & Randall,
    2011; Borghesani et al., MSSP 36, 2013). Discrete lines (shaft, mesh,
    electrical) and the structure's resonances are flattened alike, while
    impacts, whose energy is phase-aligned across many frequencies, stay
    impulsive: the envelope of the whole prewhitened band shows a fault's
    repetition without a band to choose, and no single strong resonance or
    tone can dominate it.

    Parameters
    ----------
    x : array_like
        Signals along the last axis.

    Returns
    -------
    ndarray
        Same shape, zero mean; unit modulus at every other frequency that held
        power.
    """
    x = np.asarray(x, dtype=float)
    x = x - x.mean(axis=-1, keepdims=True)
    spectrum = np.fft.rfft(x, axis=-1)
    modulus = np.abs(spectrum)
    flat = np.divide(spectrum, modulus, out=np.zeros_like(spectrum), where=modulus > 0)
    flat[..., 0] = 0.0  # the mean stays removed
    return np.fft.irfft(flat, n=x.shape[-1], axis=-1)


#: Anti-aliasing cut-off of :func:`angular_resample`, as a fraction of the angle
#: sampling's Nyquist frequency at the record's slowest speed: low enough that a
#: zero-phase order-8 Butterworth is 30 dB down where content would fold back.
ANTI_ALIAS_FRACTION = 0.8


def angular_resample(x, speed, fs, samples_per_rev, *, anti_alias=True):
    """Resample a signal at equal increments of the angle that ``speed`` integrates to.

    Parameters
    ----------
    x : array_like
        Signal sampled at fs.
    speed : array_like
        Angular speed of the reference shaft at the same instants [rad/s]
        (for an IAS record, the IAS itself).
    fs : float
        Sampling rate [Hz].
    samples_per_rev : int
        Samples per revolution of the reference shaft.
    anti_alias : bool
        Low-pass ``x`` first, as order tracking does, where the angle
        sampling is slower than fs: a zero-phase (scipy.signal.sosfiltfilt)
        order-8 Butterworth at :data:`ANTI_ALIAS_FRACTION` of the angle
        sampling's Nyquist frequency at the slowest speed,
        ``samples_per_rev / 2 * min(speed) / (2 pi)`` [Hz]. Without it,
        whatever lies above that frequency folds into the orders kept: white
        noise at fs resampled to a third of fs comes out three times as
        dense per order.

    Returns
    -------
    angle : ndarray
        Angles of the new samples [rad].
    y : ndarray
        The signal at those angles (cubic interpolation).
    """
    x = _check(x, fs)
    speed = np.asarray(speed, dtype=float)
    if speed.shape != x.shape[-1:]:
        raise ValueError(f"speed has shape {speed.shape}: accepted {x.shape[-1:]} like x")
    if np.any(speed <= 0):
        raise ValueError("speed must be > 0 rad/s throughout")
    if anti_alias:
        cutoff = ANTI_ALIAS_FRACTION * samples_per_rev / 2 * speed.min() / (2 * np.pi)
        if cutoff < ANTI_ALIAS_FRACTION * fs / 2:
            sos = scipy.signal.butter(8, cutoff, fs=fs, output="sos")
            x = scipy.signal.sosfiltfilt(sos, x, axis=-1)
    theta = scipy.integrate.cumulative_trapezoid(speed, dx=1.0 / fs, initial=0.0)
    d_angle = 2 * np.pi / samples_per_rev
    angle = np.arange(0.0, theta[-1], d_angle)
    spline = scipy.interpolate.CubicSpline(theta, x, axis=-1)
    return angle, spline(angle)


def order_spectrum(x, speed, fs, samples_per_rev=64, *, window="hann"):
    """Power spectrum in orders of the reference shaft, by angular resampling.

    Returns
    -------
    orders : ndarray
        Orders (events per revolution of the reference shaft).
    p : ndarray
        Power of each line.
    """
    _, y = angular_resample(x, speed, fs, samples_per_rev)
    return power_spectrum(y, samples_per_rev, window=window)


def coherence(x, y, fs, *, nperseg=None, window="hann"):
    """Magnitude-squared coherence (scipy.signal.coherence): f [Hz], C_xy in [0, 1]."""
    x = _check(x, fs, "x")
    y = _check(y, fs, "y")
    if x.shape != y.shape:
        raise ValueError(f"x has shape {x.shape} and y {y.shape}: accepted equal shapes")
    nperseg = nperseg or min(x.shape[-1], 1024)
    return scipy.signal.coherence(x, y, fs=fs, window=window, nperseg=nperseg, axis=-1)


def _near(f, frequency, width):
    """The slice of a uniform grid ``f`` that holds every point within ``width`` of
    ``frequency`` (two bins to spare), so that a mask need not scan the whole grid."""
    df = f[1] - f[0]
    lo = max(int(math.floor((frequency - width - f[0]) / df)) - 2, 0)
    hi = min(int(math.ceil((frequency + width - f[0]) / df)) + 3, f.size)
    return slice(lo, max(hi, lo))


def line_level(f, p, frequency, tolerance_bins=1):
    """Largest power within ``tolerance_bins`` lines of a frequency, and where it is.

    Returns
    -------
    level : float
        The largest line power in the window.
    at : float
        Its frequency [Hz].
    """
    f = np.asarray(f)
    df = f[1] - f[0]
    width = tolerance_bins * df + 1e-12
    near = _near(f, frequency, width)
    sel = np.abs(f[near] - frequency) <= width
    if not sel.any():
        raise ValueError(f"frequency {frequency} Hz is outside the spectrum")
    i = near.start + np.flatnonzero(sel)[np.argmax(np.asarray(p)[..., near][..., sel],
                                                   axis=-1)]
    return float(np.asarray(p)[..., i]), float(f[i])


def background_level(f, p, frequency, half_width, exclude_bins=2):
    """Median line power in a band around a frequency, the line itself excluded."""
    f = np.asarray(f)
    df = f[1] - f[0]
    near = _near(f, frequency, half_width)
    dist = np.abs(f[near] - frequency)
    sel = (dist <= half_width) & (dist > exclude_bins * df)
    return float(np.median(np.asarray(p)[..., near][..., sel]))


def family_levels(f, p, fundamental, harmonics=3, tolerance_bins=1):
    """Line levels at the first harmonics of a fundamental: ``(k f0, level)`` pairs."""
    out = []
    for k in range(1, harmonics + 1):
        if k * fundamental < f[-1]:
            out.append((k * fundamental, line_level(f, p, k * fundamental, tolerance_bins)[0]))
    return out


def peak_prominence_db(f, p, frequency, tolerance_bins=1):
    """Prominence [dB] of the strongest spectral peak within ``tolerance_bins`` of a frequency.

    The prominence (scipy.signal.peak_prominences on 10 log10 p) is how far a
    peak stands above the higher of the two valleys that separate it from
    higher ground; 0 when there is no peak there. Unlike a ratio to a local
    median, it does not mistake the skirt of a strong neighbouring line for a
    line of its own.
    """
    f = np.asarray(f)
    level = 10 * np.log10(np.maximum(np.asarray(p, dtype=float), 1e-300))
    peaks, props = scipy.signal.find_peaks(level, prominence=0)
    df = f[1] - f[0]
    near = np.abs(f[peaks] - frequency) <= tolerance_bins * df + 1e-12
    return float(props["prominences"][near].max()) if near.any() else 0.0


def fault_contributions(compound, singles, healthy, fs, *, nperseg=1024, band=None):
    """Each fault's contribution to a compound fault, from coherence (seed paper).

    The fault-induced parts are the records minus the healthy record from the
    same start and operating condition: ``d = x_compound - x_healthy`` and
    ``d_k = x_k - x_healthy`` for each fault k simulated alone. The mean
    magnitude-squared coherence of d_k with d over a band,

        gamma_k = mean_{f in band} C_{d_k d}(f),

    measures how much of the compound response fault k explains, and the
    contributions are these, normalised to sum to one:

        c_k = gamma_k / sum_j gamma_j.

    Parameters
    ----------
    compound : array_like
        The compound-fault record.
    singles : sequence of array_like
        One record per fault, each fault alone.
    healthy : array_like
        The healthy record.
    fs : float
        Sampling rate [Hz].
    nperseg : int
        Welch segment length of the coherence estimate.
    band : (float, float), optional
        Frequency band averaged over [Hz]; default (0, fs/2], DC excluded.

    Returns
    -------
    contributions : ndarray
        c_k, one per fault, summing to 1 (all equal if no coherence at all).
    gamma : ndarray
        The band-mean coherences gamma_k.
    """
    healthy = np.asarray(healthy, dtype=float)
    d = np.asarray(compound, dtype=float) - healthy
    if len(singles) == 0:
        raise ValueError("singles is empty: accepted one record per fault")
    parts = np.asarray(singles, dtype=float) - healthy
    # Every fault in one scipy call: three times faster than a call per fault where the
    # coherence baseline holds ~20 signatures a record.
    f, c = coherence(parts, np.broadcast_to(d, parts.shape), fs,
                     nperseg=min(nperseg, d.shape[-1]))
    lo, hi = band if band is not None else (0.0, fs / 2)
    sel = (f > lo) & (f <= hi)
    if not sel.any():
        raise ValueError(f"band = {band!r} holds no frequency of the coherence estimate")
    gamma = np.nan_to_num(c[:, sel]).mean(axis=1)
    total = gamma.sum()
    contributions = gamma / total if total > 0 else np.full(len(singles), 1.0 / len(singles))
    return contributions, gamma


def fault_energy_shares(compound, singles, healthy):
    """Each fault's share of a compound's fault response, by energy, and the interaction.

    The fault responses are fluctuations (each minus its own mean) of the
    records minus the healthy record of the same start, condition and
    randomness (the same unit, the same ``sim.Effects`` seed):

        r   = fluctuation(x_compound - x_healthy)
        r_k = fluctuation(x_k        - x_healthy)     (fault k alone)

    With E_k = sum r_k^2 (the energy of fault k's own response),

        share_k     = E_k / sum_j E_j
        interaction = ||r - sum_k r_k||^2 / ||r||^2

    A share follows its fault's amplitude: E_k grows with fault k's
    severity and tends to 0 with it, while E_j of the other faults do not
    depend on it. The interaction is the part of the compound's fault
    response that the sum of the single responses does not explain, as a
    fraction of that response's energy: 0 for a single fault (its record is
    the compound, so r = r_1 exactly) and wherever the faults superpose
    linearly; above 1 when the sum of the
    single responses is further from the compound's response than zero is
    (responses that cancel or shift each other in the compound).

    Degenerate cases: with no fault response at all (every E_k = 0) the
    shares are equal, 1/m, as :func:`fault_contributions` does; with
    ||r|| = 0 the interaction is 0 if every r_k is 0 too (nothing to
    explain) and +inf otherwise (the single responses cancel exactly in the
    compound).

    Parameters
    ----------
    compound : array_like
        The compound-fault record (n_samples,), any unit (an IAS [rad/s]).
    singles : sequence of array_like
        One record per fault of the compound, each fault alone, same shape.
    healthy : array_like
        The healthy record, same shape.

    Returns
    -------
    shares : ndarray
        share_k, one per fault, in [0, 1], summing to 1.
    interaction : float
        The interaction residual, >= 0 (see above).
    """
    if len(singles) == 0:
        raise ValueError("singles is empty: accepted one record per fault")
    healthy = np.asarray(healthy, dtype=float)
    if healthy.ndim != 1:
        raise ValueError(f"healthy has shape {healthy.shape}: accepted one record (n_samples,)")
    records = [np.asarray(compound, dtype=float), *(np.asarray(s, dtype=float)
                                                    for s in singles)]
    for name, x in zip(["compound", *(f"singles[{k}]" for k in range(len(singles)))],
                       records, strict=True):
        if x.shape != healthy.shape:
            raise ValueError(f"{name} has shape {x.shape} and healthy {healthy.shape}: "
                             "accepted equal shapes")
    r, *parts = (fluctuation(x - healthy) for x in records)
    energy = np.array([np.dot(p, p) for p in parts])
    total = energy.sum()
    shares = energy / total if total > 0 else np.full(len(parts), 1.0 / len(parts))
    rest = r - np.sum(parts, axis=0)
    r_energy = float(np.dot(r, r))
    if r_energy > 0:
        interaction = float(np.dot(rest, rest)) / r_energy
    else:
        interaction = 0.0 if total == 0 else float("inf")
    return shares, interaction


def spectral_kurtosis(x, fs, band=None, *, order=4):
    """Spectral kurtosis of a band: ``<|c|^4> / <|c|^2>^2 - 2`` of its complex envelope c.

    ``|c|`` is :func:`envelope` of the band (Butterworth band-pass of ``order``,
    zero phase, then Hilbert). Gaussian noise gives 0, a steady sine -1, and
    repetitive impacts, such as a spall's, large positive values (Antoni,
    MSSP 20, 2006).
    """
    e2 = envelope(x, fs, band, order=order) ** 2
    return float(np.mean(e2 * e2, axis=-1) / np.mean(e2, axis=-1) ** 2 - 2.0)


def kurtogram_band(x, fs, *, min_bandwidth, min_frequency=0.0, top=0.95, max_levels=8,
                   order=4):
    """The demodulation band of largest spectral kurtosis, from a coarse kurtogram.

    A light version of Antoni's fast kurtogram (MSSP 21, 2007) on a dyadic
    filter bank: at level k = 1, 2, ... the bands are (fs/2) / 2^k wide and
    overlap by half, ``[j B/2, j B/2 + B]``; each is clipped to
    ``[min_frequency, top * fs/2]`` (the top few per cent of the Nyquist band
    are left to the anti-alias filter), and kept if it is still at least
    ``min_bandwidth`` wide. Levels stop when the bands get narrower than that
    (or after ``max_levels``). The spectral kurtosis of every band is
    :func:`spectral_kurtosis` with the same Butterworth band-pass
    :func:`envelope` uses, so the chosen band is demodulated exactly as
    ranked.

    Parameters
    ----------
    x : array_like
        One signal.
    fs : float
        Sampling rate [Hz].
    min_bandwidth : float
        Narrowest band accepted [Hz]; the envelope of a band B wide holds
        modulation frequencies up to about B, so it must exceed the fault
        frequencies to be read.
    min_frequency : float
        Lowest band edge accepted [Hz].
    top : float
        Highest band edge accepted, as a fraction of fs/2.
    max_levels : int
        Most levels of the filter bank.
    order : int
        Butterworth order of the band-passes.

    Returns
    -------
    band : tuple of float
        (low, high) edges of the chosen band [Hz].
    kurtosis : float
        Its spectral kurtosis.
    candidates : ndarray
        (n_bands, 3): low [Hz], high [Hz], spectral kurtosis of every band tried.

    Raises
    ------
    ValueError
        If no band of ``min_bandwidth`` fits between ``min_frequency`` and
        ``top * fs/2``.
    """
    x = _check(x, fs)
    if x.ndim != 1:
        raise ValueError(f"x has shape {x.shape}: accepted one signal (1-D)")
    nyquist = fs / 2
    low_edge = max(float(min_frequency), 1e-4 * fs)
    high_edge = top * nyquist
    rows = []
    for level in range(1, max_levels + 1):
        width = nyquist / 2 ** level
        if width < min_bandwidth:
            break
        for j in range(2 ** (level + 1) - 1):
            lo, hi = max(j * width / 2, low_edge), min(j * width / 2 + width, high_edge)
            if hi - lo >= min_bandwidth and not any(r[0] == lo and r[1] == hi for r in rows):
                rows.append((lo, hi, spectral_kurtosis(x, fs, (lo, hi), order=order)))
    if not rows:
        raise ValueError(f"no band {min_bandwidth:.4g} Hz wide fits between {low_edge:.4g} Hz "
                         f"and {high_edge:.4g} Hz (fs = {fs} Hz)")
    candidates = np.array(rows)
    best = int(np.argmax(candidates[:, 2]))
    return ((float(candidates[best, 0]), float(candidates[best, 1])),
            float(candidates[best, 2]), candidates)
