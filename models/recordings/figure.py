"""The figure of a diagnosis: the recording's spectrum and its envelope spectrum.

:func:`write_figure` draws what :func:`models.classical.line_test.analyse` measured:
every family's search window, its kinematic harmonics and the line found.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sim import analysis
from sim.bearing_kinematics import FAMILIES, LABELS, SYMBOLS, BearingKinematics
from sim.parameters import PARTS

from ..classical.line_test import ALPHA, DRAWN_HARMONICS, SLIP

COLOURS = {"inner": "tab:blue", "outer": "tab:red", "ball": "tab:green", "cage": "tab:brown"}
"""Colour of each family of :data:`sim.bearing_kinematics.FAMILIES`."""


def _db(p):
    return 10 * np.log10(np.maximum(p, 1e-300))


def _pooled(f, p, points, db=False):
    """Largest line of each run of lines, for drawing about ``points`` of them."""
    n = max(1, f.size // points)
    m = (f.size // n) * n
    pooled = p[:m].reshape(-1, n).max(axis=1)
    return f[:m].reshape(-1, n)[:, 0], _db(pooled) if db else pooled


def write_figure(path, x, fs: float, kinematics: BearingKinematics, report: dict,
                 spectra: dict, title: str, dpi: int = 90) -> Path:
    """The signal's spectrum with the band, and the envelope spectrum with every family.

    Parameters
    ----------
    path : path-like
        The PNG to write.
    x : ndarray
        The signal.
    fs : float
        Its sampling rate [Hz].
    kinematics : sim.bearing_kinematics.BearingKinematics
        The fault frequencies it was judged at [Hz].
    report, spectra : dict
        What :func:`models.classical.line_test.analyse` returned.
    title : str
        The figure's title.
    dpi : int
        Resolution.

    Returns
    -------
    pathlib.Path
        The file written.

    Notes
    -----
    Top: the power spectrum of the signal [dB] with the demodulation band
    shaded. Bottom: the envelope spectrum [dB re its median] up to 3.5 times
    the highest fault frequency; each family's search window is shaded, its
    kinematic harmonics dotted and the harmonics of the line found solid,
    with the strength and margin in the legend.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    kin = kinematics
    fig = Figure(figsize=(10, 8), layout="constrained")
    FigureCanvasAgg(fig)
    ax_p, ax_e = fig.subplots(2, 1, height_ratios=(1, 1.6))
    fig.suptitle(title, fontsize=10)

    f, p = analysis.power_spectrum(x, fs)
    ax_p.plot(*_pooled(f, p, 2000, db=True), lw=0.5, color="0.2")
    band = spectra["band"]
    b = report["band"]
    if band is not None:
        ax_p.axvspan(*band, color="tab:orange", alpha=0.25,
                     label=f"demodulation band {band[0]:.0f}-{band[1]:.0f} Hz")
        ax_p.legend(fontsize=8, loc="upper right")
    ax_p.set_xlim(0, fs / 2)
    ax_p.set_xlabel("frequency [Hz]")
    ax_p.set_ylabel("power [dB]")
    ax_p.set_title(f"power spectrum of the recording; demodulated: {b['criterion']}, "
                   f"prewhitening {b['prewhitening']}, spectral kurtosis "
                   f"{b['spectral_kurtosis']:.2f}", fontsize=9)
    ax_p.grid(alpha=0.3)

    fe, pe = spectra["f"], spectra["p"]
    top = (DRAWN_HARMONICS + 0.5) * max(kin.frequency(part) for part in PARTS)
    sel = (fe > 0) & (fe <= top)
    median = np.median(pe[sel])  # the 0 dB of the envelope axis
    fd, pd = _pooled(fe[sel], pe[sel], 1500)
    level = _db(pd) - _db(median)
    ax_e.plot(fd, level, lw=0.6, color="0.2")
    ax_e.set_xlim(0, top)
    hi = level.max()
    ax_e.set_ylim(-5, hi + 14)
    for family in FAMILIES:
        e = report["families"][family]
        f0, at, colour = e["frequency_hz"], e["found_hz"], COLOURS[family]
        if family == "cage":
            strength = ("unresolved" if e["strength_db"] is None
                        else f"{e['strength_db']:.1f} dB")
            label = f"FTF cage {f0:.2f} Hz: {strength} (information)"
        else:
            mark = "FAULT" if e["present"] else "-"
            label = (f"{SYMBOLS[family]} {LABELS[family]} {f0:.2f} Hz: {e['strength_db']:.1f} dB, "
                     f"threshold {e['threshold_db']:.1f} dB, margin {e['margin_db']:+.1f} dB"
                     f"  {mark}")
        ax_e.axvspan(f0 * (1 - SLIP), f0 * (1 + SLIP), color=colour, alpha=0.18, label=label)
        present = bool(e["present"])
        for k in range(1, DRAWN_HARMONICS + 1):
            if k * f0 < top:
                ax_e.axvline(k * f0, color=colour, lw=0.8, ls=":")
            if present and k * at < top:
                ax_e.axvline(k * at, color=colour, lw=1.2, alpha=0.8)
            if (present or k == 1) and k * f0 < top:
                ax_e.text(k * (at if present else f0), hi + 13, f"{k}{SYMBOLS[family]}",
                          color=colour, fontsize=7, rotation=90, ha="right", va="top")
        found = float(_db(pe[np.argmin(np.abs(fe - at))]) - _db(median))
        ax_e.plot([at], [found], "o", ms=4, color=colour)
    fig.legend(loc="outside lower center", ncol=2, fontsize=8, frameon=False,
               title=f"verdict: {report['verdict']}   (alpha = {ALPHA}; clutter threshold "
                     f"{report['method']['clutter_threshold_db']:.1f} dB)",
               title_fontsize=9)
    ax_e.set_xlabel("frequency [Hz]")
    ax_e.set_ylabel("envelope power [dB re median]")
    ax_e.set_title(f"envelope spectrum ({report['method']['resolution_hz']:.3g} Hz lines, the "
                   f"largest of each few drawn)\nshaded: search windows (+-{100 * SLIP:g} %); "
                   "dotted: kinematic harmonics; dot: line found; solid: its harmonics, for "
                   "the families reported", fontsize=8.5)
    ax_e.grid(alpha=0.3)

    from sim.figures import save_png

    return save_png(fig, path, dpi)
