"""A rig's housing modes identified from its healthy recording alone (issue 40's rule).

docs/RIG_CLASSIFIER.md, "v4": the modes of a rig's housing are not published, and no
fault recording may set them. A healthy machine's own background (its bearings'
rolling, the shaft, the motor) rings the housing's structural modes too, so they stand
as broad peaks in the healthy recording's spectrum: :func:`healthy_housing_modes` takes
the most prominent of them, by a rule fixed before it was run.
"""

from __future__ import annotations

import numpy as np
import scipy.signal

NPERSEG = 4096
"""Welch segment [samples]: 0.34 s at 12 kHz, a 2.9 Hz bin, far finer than a housing
mode's half-power width (2 zeta f: 70 Hz for 1 % damping at 3.5 kHz)."""


SMOOTH_HZ = 100.0
"""Width of the running median the PSD [dB] is smoothed with before its peaks are read
[Hz]: wider than twice a line, narrower than a mode's hump at 2 % damping above
2.5 kHz."""


def healthy_housing_modes(x, fs: float, count: int = 3, low_hz: float = 800.0,
                          high_fraction: float = 0.45, spacing_hz: float = 200.0
                          ) -> np.ndarray:
    """The ``count`` most prominent spectral peaks of a healthy recording [Hz].

    The Welch PSD (Hann, :data:`NPERSEG` samples, half overlap) in dB, smoothed by a
    running median over :data:`SMOOTH_HZ` (the narrow lines of the shaft, the supply
    and the bearing removed), its peaks between ``low_hz`` and ``high_fraction * fs``
    at least ``spacing_hz`` apart (:func:`scipy.signal.find_peaks`), ranked by
    prominence: how far each stands above the higher of the valleys around it.

    Parameters
    ----------
    x : array_like
        The healthy recording, 1-D [any unit].
    fs : float
        Its sampling rate [Hz].

    Returns
    -------
    ndarray
        Up to ``count`` frequencies [Hz], most prominent first.

    Raises
    ------
    ValueError
        For a recording shorter than one segment, or a band that holds no bin.
    """
    x = np.asarray(x, float)
    if x.ndim != 1 or x.size < NPERSEG:
        raise ValueError(f"x has shape {x.shape}: accepted a 1-D recording of at least "
                         f"{NPERSEG} samples")
    if not (count >= 1 and 0 < low_hz < high_fraction * fs <= fs / 2 and spacing_hz > 0):
        raise ValueError(f"count = {count}, low_hz = {low_hz}, high_fraction = "
                         f"{high_fraction}, spacing_hz = {spacing_hz}: accepted count >= 1, "
                         f"0 < low_hz < high_fraction fs <= fs / 2, spacing_hz > 0")
    f, p = scipy.signal.welch(x - x.mean(), fs, window="hann", nperseg=NPERSEG)
    df = f[1] - f[0]
    db = 10 * np.log10(np.maximum(p, np.finfo(float).tiny))
    # a running median over SMOOTH_HZ: a line narrower than half of it (the shaft's,
    # the supply's, a bearing's tones) is gone, a mode's hump stays
    db = scipy.signal.medfilt(db, 2 * int(SMOOTH_HZ / df / 2) + 1)
    band = (f >= low_hz) & (f <= high_fraction * fs)
    peaks, props = scipy.signal.find_peaks(db, distance=max(1, int(spacing_hz / df)),
                                           prominence=0.0)
    inside = band[peaks]
    peaks, prominence = peaks[inside], props["prominences"][inside]
    return f[peaks[np.argsort(-prominence, kind="stable")[:count]]]
