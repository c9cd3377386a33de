"""The envelope line test of one signal: is each fault family's line there? :func:`analyse`.

Given a signal, its sampling rate and the bearing's fault frequencies
(:class:`sim.bearing_kinematics.BearingKinematics`), it demodulates the
signal and judges each family of :data:`sim.parameters.PARTS` (inner race,
outer race, ball) in the envelope spectrum; the cage line is measured for
information. :mod:`models.recordings.diagnose` is the command and library call around it.

Method
------
1. **Prewhitening and band.** An acceleration is prewhitened by its cepstrum
   (:func:`sim.analysis.prewhiten`: flat amplitude spectrum, phase kept;
   Sawalhi & Randall 2011, Borghesani et al., MSSP 36, 2013, one of the
   methods of Smith & Randall's CWRU benchmark, MSSP 64-65, 2015) and
   demodulated over its whole band. Shaft and mesh lines and the strongest
   resonances no longer decide the envelope; impacts, phase-aligned across
   the band, still do. The band of largest spectral kurtosis of the raw
   signal (:func:`sim.analysis.kurtogram_band`: candidate bands above, and at
   least as wide as, 4 times the highest fault frequency) is the option
   ``--prewhiten none --band sk``: it lets one strong resonance or a weak
   modulation of the race frequencies decide the verdict (it reports CWRU
   118.mat, a ball fault, as an outer-race fault; docs/REAL_DATA.md). An IAS
   (``--ias``, and our own records' IAS channels) is neither prewhitened nor
   band-passed, as the envelope baseline (:mod:`models.classical.envelope`) does: the
   drivetrain low-passes the impacts, there is no resonance to pick.
   ``--prewhiten cepstrum|none`` and ``--band LO HI|full|sk`` override.
2. **Envelope spectrum.** :func:`sim.analysis.envelope_spectrum` (one Hann
   periodogram of the whole record, resolution 1/T).
3. **Strength of a family.** Its fundamental f0 (BPFO, BPFI, BSF) is looked
   for within +-``SLIP`` = 2 % (plus one line): rolling elements slip by 1-2 %
   (Randall & Antoni, MSSP 25, 2011) and a nominal shaft speed is seldom
   exact. The strength is the largest envelope line there over the local
   background (:func:`sim.analysis.line_level` over
   :func:`sim.analysis.background_level`: the median of the lines within
   +-f0/2, the search window excluded), in dB. Only the fundamental is
   judged: for a deep-groove bearing with gamma = d/D near 0.2 (the CWRU
   6205 has 0.203) 3 BPFO and 2 BPFI lie within 0.7 % of each other, so a
   harmonic of one family can stand in another's window. The levels of the
   first 5 harmonics at the kinematic frequencies are reported too
   (``harmonics_db``), computed exactly as the envelope baseline's features
   (:func:`models.classical.envelope.family_features`), so that the command and the
   benchmark agree.
4. **Threshold.** One number, the false-alarm probability ``ALPHA`` = 0.01
   per fault family and recording, chosen a priori, sets two thresholds, and a
   family is reported when its strength exceeds both:

   - *noise*: the lines of a periodogram of a noise-like envelope are
     exponentially distributed about their mean, so one line exceeds r times
     the median (ln 2 times the mean) with probability 2^-r; the largest of
     the N lines of a search window exceeds r with probability
     1 - (1 - 2^-r)^N, and the threshold is the r where that is ALPHA
     (10 to 11.5 dB for the 12 to 134 lines of the windows of the public
     recordings in docs/REAL_DATA.md);
   - *clutter*: a real envelope spectrum also holds lines that no bearing
     fault makes (shaft harmonics, electrical and structural lines). The same
     strength is measured at decoy frequencies spaced by SLIP/4 on a log
     scale from half the lowest to twice the highest fault frequency, except
     where a window would touch a fault family's first 3 harmonics or their
     first modulation sidebands (:meth:`BearingKinematics.modulation`), on
     past that if needed until there are 2/ALPHA of them. The
     clutter threshold is the decoy strength that only a fraction ALPHA of
     the decoys reach: were the fault frequency an arbitrary frequency of
     this spectrum, it would beat that with probability <= ALPHA (a
     constant-false-alarm-rate detector on the recording's own clutter).

   The margin is the strength minus the larger threshold. The cage line is
   printed for information only (none of our fault kinds has it).
"""

from __future__ import annotations

import math

import numpy as np

from sim import analysis
from sim.bearing_kinematics import FAMILIES, LABELS, SYMBOLS, BearingKinematics
from sim.parameters import PARTS

from ..errors import InputError

SLIP = 0.02
"""Half-width of the search window of a fundamental, relative to it (slip and speed error)."""
ALPHA = 0.01
"""False-alarm probability per fault family and recording (both thresholds)."""
BASELINE_HARMONICS = 5
"""Harmonics of each family whose levels are reported (the envelope baseline's default)."""
DRAWN_HARMONICS = 3
"""Harmonics marked in the figure and kept out of the clutter estimate."""
PREWHITENING = ("cepstrum", "none")
"""Accepted ``prewhiten`` choices (module docstring, step 1)."""
MIN_DECOYS = math.ceil(2 / ALPHA)
"""Fewest decoys sought for the clutter threshold (its ALPHA quantile is then the
second strongest or beyond)."""

def noise_threshold_db(n_lines: int, alpha: float = ALPHA) -> float:
    """Strength [dB over the median] the largest of n noise lines exceeds with probability alpha.

    Lines of a periodogram of noise are exponential about their mean; over the
    median (ln 2 times the mean) one exceeds r with probability 2^-r.
    """
    r = -math.log2(-math.expm1(math.log1p(-alpha) / n_lines))
    return 10 * math.log10(r)


def noise_p_value(strength_db: float, n_lines: int) -> float:
    """Probability that the largest of n noise lines is at least this strong."""
    r = 10 ** (strength_db / 10)
    return float(-math.expm1(n_lines * math.log1p(-(2.0 ** -r)))) if r < 1e3 else 0.0


def line_strength(f, p, f0):
    """Strongest envelope line within +-SLIP of f0 over the local background.

    Returns
    -------
    strength : float
        [dB]
    at : float
        Its frequency [Hz].
    n_lines : int
        Lines searched.
    """
    df = f[1] - f[0]
    tol = SLIP * f0 / df + 1
    level, at = analysis.line_level(f, p, f0, tolerance_bins=tol)
    n_lines = int(np.count_nonzero(np.abs(f - f0) <= tol * df + 1e-12))
    dist = np.abs(f - f0)
    if np.count_nonzero((dist <= 0.5 * f0) & (dist > (tol + 2) * df)) < 4:
        return math.nan, at, n_lines  # too few lines for a background
    background = analysis.background_level(f, p, f0, 0.5 * f0, exclude_bins=tol + 2)
    return 10 * math.log10(max(level, 1e-300) / max(background, 1e-300)), at, n_lines


def baseline_levels(f, p, f0, fm, harmonics=BASELINE_HARMONICS):
    """Levels [dB] at k f0, k = 1..harmonics, as :func:`models.classical.envelope.family_features`.

    The largest line within one line of k f0 over the median within +-f0/2 (two
    lines excluded); None where k f0 plus the sideband spacing fm passes the
    spectrum's end.
    """
    out = []
    for k in range(1, harmonics + 1):
        centre = k * f0
        if centre + fm >= f[-1]:
            out.append(None)
            continue
        bg = analysis.background_level(f, p, centre, 0.5 * f0) + 1e-300
        out.append(float(10 * np.log10(analysis.line_level(f, p, centre)[0] / bg)))
    return out


def explained_lines(kin: BearingKinematics, top: float) -> list[float]:
    """Fault-family lines (first harmonics and their first sidebands) below ``top`` [Hz]."""
    lines = []
    for family in FAMILIES:
        f0, fm = kin.frequency(family), kin.modulation(family)
        for k in range(1, DRAWN_HARMONICS + 1):
            for j in ((-1, 0, 1) if fm > 0 else (0,)):
                c = k * f0 + j * fm
                if 0 < c < top:
                    lines.append(c)
    return lines


def clutter_strengths(f, p, kin: BearingKinematics) -> tuple[np.ndarray, np.ndarray]:
    """Decoy frequencies [Hz] and their strengths [dB] (module docstring, step 4).

    Decoys are spaced by SLIP/4 on a log scale from half the lowest fault
    frequency, as far as twice the highest and on until there are
    ``MIN_DECOYS`` of them (short records and crowded families leave few free
    frequencies near the faults), but no higher than a background window fits
    in the spectrum; frequencies whose window would touch an
    :func:`explained_lines` line are skipped.
    """
    f0 = [kin.frequency(part) for part in PARTS]
    df = f[1] - f[0]
    grid = np.exp(np.arange(math.log(0.5 * min(f0)), math.log(f[-1] / 1.5), SLIP / 4))
    keep = np.ones(grid.size, bool)
    for c in explained_lines(kin, f[-1]):
        keep &= np.abs(grid - c) > SLIP * (grid + c) + 2 * df
    decoys = grid[keep]
    enough = max(int(np.searchsorted(decoys, 2 * max(f0), side="right")), MIN_DECOYS)
    decoys = decoys[:enough]
    strengths = np.array([line_strength(f, p, g)[0] for g in decoys])
    finite = np.isfinite(strengths)
    return decoys[finite], strengths[finite]


def choose_prewhitening(prewhiten, quantity):
    """``cepstrum`` or ``none``: the given choice, else cepstrum for all but an IAS."""
    if prewhiten in (None, "auto"):
        return "none" if quantity == "ias" else "cepstrum"
    if prewhiten not in PREWHITENING:
        raise InputError(f"prewhiten = {prewhiten!r}: accepted {', '.join(PREWHITENING)}")
    return prewhiten


def choose_band(x, fs, kin, band, quantity, prewhitened=False):
    """Demodulation band: ``(band or None, criterion text, kurtogram candidates or None)``.

    Unless given, the whole band for an IAS or a prewhitened signal, else the
    band of largest spectral kurtosis.
    """
    f_max = max(kin.frequency(part) for part in PARTS)
    if band in (None, "auto"):
        band = "full" if quantity == "ias" or prewhitened else "sk"
    if band == "full":
        return None, "full band (no band-pass)", None
    if band == "sk":
        try:
            chosen, _, cands = analysis.kurtogram_band(
                x, fs, min_bandwidth=4 * f_max, min_frequency=4 * f_max)
        except ValueError as exc:
            return None, f"full band ({exc})", None
        return chosen, f"largest spectral kurtosis of {len(cands)} bands", cands
    return check_band(band, fs), "given (--band)", None


def check_band(band, fs):
    """A checked band: None, "auto", "full", "sk", or (low, high), 0 < low < high < fs/2."""
    if band is None or (isinstance(band, str) and band in ("auto", "full", "sk")):
        return band
    try:
        lo, hi = (float(v) for v in band)
    except (TypeError, ValueError):
        raise InputError(f"band = {band!r}: accepted (low, high) [Hz], 'full', 'sk' or "
                         "'auto'") from None
    if not 0 < lo < hi < fs / 2:
        raise InputError(f"--band {lo:g} {hi:g}: accepted 0 < low < high < fs/2 = "
                         f"{fs / 2:g} Hz")
    return lo, hi


def analyse(x, fs: float, kinematics: BearingKinematics, *, quantity: str = "signal",
            band=None, prewhiten=None) -> tuple[dict, dict]:
    """Judge every fault family of one signal.

    Parameters
    ----------
    x : ndarray
        The signal.
    fs : float
        Its sampling rate [Hz].
    kinematics : sim.bearing_kinematics.BearingKinematics
        The bearing's fault frequencies [Hz] (:func:`models.recordings.setup.setup`).
    quantity : str
        ``acceleration``, ``ias`` or ``signal``: an IAS is neither prewhitened
        nor band-passed unless asked (module docstring, step 1).
    band : None, "auto", "full", "sk" or (float, float)
        Demodulation band (:func:`choose_band`).
    prewhiten : None, "auto", "cepstrum" or "none"
        Cepstral prewhitening (:func:`choose_prewhitening`).

    Returns
    -------
    report : dict
        JSON-ready: ``band`` (with ``prewhitening``), ``method``, ``families`` (per
        family of :data:`sim.bearing_kinematics.FAMILIES`: ``frequency_hz``,
        ``order``, ``found_hz``, ``offset_percent``, ``strength_db``,
        ``noise_threshold_db``, ``clutter_threshold_db``, ``threshold_db``,
        ``margin_db``, ``p_value``, ``present``, ``harmonics_db``), ``faults``
        (the parts whose family is present) and ``verdict``.
    spectra : dict
        Arrays for the figure.
    """
    kin = kinematics
    whitening = choose_prewhitening(prewhiten, quantity)
    y = analysis.prewhiten(x) if whitening == "cepstrum" else x
    chosen, criterion, cands = choose_band(y, fs, kin, band, quantity,
                                           prewhitened=whitening == "cepstrum")
    f, p = analysis.envelope_spectrum(y, fs, chosen)
    decoys, strengths = clutter_strengths(f, p, kin)
    m = strengths.size
    k = math.floor(ALPHA * (m + 1))
    if k < 1:
        raise InputError(f"only {m} decoy frequencies free of fault lines in the envelope "
                         f"spectrum: the clutter threshold needs >= {math.ceil(1 / ALPHA) - 1} "
                         "(a longer record resolves more)")
    ranked = np.sort(strengths)[::-1]
    clutter = float(ranked[k - 1])
    families = {}
    for family in FAMILIES:
        f0, fm = kin.frequency(family), kin.modulation(family)
        s, at, n_lines = line_strength(f, p, f0)
        entry = {"symbol": SYMBOLS[family], "frequency_hz": f0, "order": f0 / kin.reference_hz,
                 "modulation_hz": fm, "found_hz": at, "offset_percent": 100 * (at / f0 - 1),
                 "strength_db": s if math.isfinite(s) else None, "lines_searched": n_lines,
                 "harmonics_db": baseline_levels(f, p, f0, fm)}
        if family in PARTS:
            noise = noise_threshold_db(n_lines)
            threshold = max(noise, clutter)
            p_clutter = (1 + int(np.count_nonzero(strengths >= s))) / (m + 1)
            entry.update(noise_threshold_db=noise, clutter_threshold_db=clutter,
                         threshold_db=threshold, margin_db=s - threshold,
                         p_value=max(noise_p_value(s, n_lines), p_clutter),
                         present=bool(s > threshold))
        else:
            entry.update(present=None, note="information only")
        families[family] = entry
    faults = [part for part in PARTS if families[part]["present"]]
    verdict = (" + ".join(f"{LABELS[part]} fault" for part in faults) if faults
               else "no bearing fault found")
    report = {
        "band": {"low_hz": None if chosen is None else chosen[0],
                 "high_hz": None if chosen is None else chosen[1], "criterion": criterion,
                 "prewhitening": whitening,
                 "spectral_kurtosis": analysis.spectral_kurtosis(y, fs, chosen)},
        "method": {"slip": SLIP, "alpha": ALPHA, "decoys": int(m),
                   "clutter_threshold_db": clutter, "resolution_hz": float(f[1] - f[0])},
        "families": families, "faults": faults, "verdict": verdict}
    return report, {"f": f, "p": p, "band": chosen, "candidates": cands}

