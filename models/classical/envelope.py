"""The practitioner's baseline: energy at each characteristic-frequency family.

For every record the carrier speed is read off the IAS itself (its mean),
which fixes the Appendix A frequencies of the planet bearing. The features of
a bearing component (inner race, outer race, balls) summarise the levels [dB
over the local background] of its family's first harmonics and of their
modulation sidebands, in the envelope spectrum and in the power spectrum of
the IAS fluctuation (the family's excess line power, the mean and the
fundamental's level over the background), plus
two impulsiveness measures (kurtosis, crest factor) that tell a spall from
waviness on the same component. Each fault kind gets
a logistic model on its component's features and a decision threshold, both
learned on the training split (the threshold maximises F1). Contributions
are the family's excess line power, shared between the kinds of a component
in proportion to their scores, normalized over the kinds judged present.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.stats

import sim
from sim import FAULT_KINDS, PARTS, analysis
from sim.parameters import part_of

from ..base import (
    Diagnosis,
    Records,
    best_threshold,
    check_criterion,
    check_labels,
    normalize_contributions,
)


def carrier_frequencies(case: sim.Case, ias_mean: float) -> sim.CharacteristicFrequencies:
    """Appendix A frequencies at the carrier speed an IAS record shows [Hz]."""
    gb = case.gearbox
    rpm = ias_mean * (gb.z_sun + gb.z_ring) / gb.z_sun * 60 / (2 * math.pi)
    if not 10 <= rpm <= 20000:
        raise ValueError(f"the IAS mean {ias_mean:.4g} rad/s gives an input speed of "
                         f"{rpm:.4g} rpm: accepted 10..20000 rpm (is this a carrier IAS?)")
    return sim.characteristic_frequencies(gb, case.bearing, sim.Operating(input_speed_rpm=rpm))


def family_levels(f, p, f0: float, fm: float, harmonics: int, slip: float = 0.0):
    """Levels [dB over the local background] of a family's lines and strongest sidebands
    in one spectrum ``(f, p)``, (harmonics, 2), and its excess line power; harmonics
    beyond the spectrum stay 0 dB. ``f0``: the family's line [Hz or orders]; ``fm``: its
    modulation (0: no sidebands). ``slip``: each line is looked for within ``slip`` of
    its frequency (:func:`line_windows`), and its excess power is the band's."""
    levels = np.zeros((harmonics, 2))
    h = np.arange(1, harmonics + 1)
    h = h[h * f0 + fm < f[-1]]
    if not h.size:
        return levels, 0.0
    centres = h * f0
    level, power, bg = line_windows(f, p, centres, 0.5 * f0, slip)
    levels[h - 1, 0] = levels[h - 1, 1] = level
    if fm:
        above = line_windows(f, p, centres + fm, 0.5 * f0, slip, bg)[0]
        below = line_windows(f, p, np.abs(centres - fm), 0.5 * f0, slip, bg)[0]
        levels[h - 1, 1] = np.maximum(above, below)
    return levels, float(np.sum(power))


def _row_medians(values, keep) -> np.ndarray:
    """``np.median(values[i][keep[i]])`` of every row at once, the same numbers (the
    middle value, or the mean of the middle two); NaN for a row that keeps none."""
    ordered = np.sort(np.where(keep, values, np.inf), axis=1)
    n = keep.sum(axis=1)
    rows = np.arange(len(n))
    upper = ordered[rows, np.minimum(n // 2, values.shape[1] - 1)]
    lower = ordered[rows, np.maximum(n // 2 - 1, 0)]
    out = np.where(n % 2 == 1, upper, (lower + upper) / 2)
    return np.where(n > 0, out, np.nan)


def _bands(f, centres, half_width, slip: float):
    """The centres and half-widths as arrays, the grid's step, and each line's band in
    bins and in ``f``'s unit (:func:`line_windows`, :func:`line_windows_rows`)."""
    centres = np.asarray(centres, float)
    half_width = np.broadcast_to(np.asarray(half_width, float), centres.shape)
    df = f[1] - f[0]
    bins = np.maximum(1, (slip * centres / df).astype(int))
    width = bins * df + 1e-12
    if slip:  # the background reaches as far beyond the band as the band reaches
        half_width = np.maximum(half_width, 2 * (bins + 1) * df)
    return centres, half_width, df, bins, width


def line_windows(f, p, centres, half_width, slip: float = 0.0, bg=None):
    """Lines' levels [dB over the local background], excess powers and backgrounds.

    For each centre of ``centres`` in one spectrum ``(f, p)`` (a uniform grid): the
    line is the strongest bin within ``max(1 bin, slip * centre)`` of it (a line that a
    slip of this fraction spreads stays found), as :func:`sim.analysis.line_level`
    finds it; its excess power is, with ``slip`` 0, the peak's over the background,
    else the band's summed excess (the power a spread line keeps). The background is
    :func:`sim.analysis.background_level` within ``half_width`` (one, or one per
    centre; with ``slip``, at least twice the band and a bin), the band and a bin beside
    it left out; ``bg`` given: those.

    Returns
    -------
    level, power, bg : ndarray
        Each (len(centres),): dB, (units of p) and (units of p).

    Raises
    ------
    ValueError
        If a centre's band holds no bin of the spectrum.
    """
    f, p = np.asarray(f), np.asarray(p)
    centres, half_width, df, bins, width = _bands(f, centres, half_width, slip)
    # every bin either window may take, two to spare, then the windows' own masks
    reach = int(np.ceil(max(width.max(), half_width.max() if bg is None else 0) / df)) + 3
    idx = np.rint((centres - f[0]) / df).astype(int)[:, None] + np.arange(-reach, reach + 1)
    inside = (idx >= 0) & (idx < f.size)
    idx = np.clip(idx, 0, f.size - 1)
    dist, power_at = np.abs(f[idx] - centres[:, None]), p[idx]
    band = inside & (dist <= width[:, None])
    if not band.any(axis=1).all():
        raise ValueError(f"frequency {centres[~band.any(axis=1)][0]} is outside the spectrum")
    line = np.where(band, power_at, -np.inf).max(axis=1)
    if bg is None:
        around = inside & (dist <= half_width[:, None]) & (dist > ((bins + 1) * df)[:, None])
        bg = _row_medians(power_at, around) + 1e-300
    bg = np.asarray(bg, float)
    if slip:
        power = np.where(band, np.maximum(power_at - bg[:, None], 0.0), 0.0).sum(axis=1)
    else:
        power = np.maximum(line - bg, 0.0)
    return 10 * np.log10(line / bg), power, bg


ROWS_AT_ONCE = 512
"""Spectra :func:`line_windows_rows` reads in one array operation: enough to leave no
Python loop to speak of, few enough that its windows (rows x lines x bins) stay tens of
megabytes on a 7,000-record split."""


def line_windows_rows(f, p, centres, half_width, slip: float = 0.0, bg=None):
    """:func:`line_windows` of many spectra on one grid at once, the same numbers.

    Row ``i`` of each result is ``line_windows(f, p[i], centres[i], half_width[i], slip,
    bg[i])`` bit for bit: each row's window reaches as far as that call's would (the
    farthest of its own lines), so that every sum over a window adds the same values in
    the same order; rows of one reach are read together, :data:`ROWS_AT_ONCE` at a time.

    Parameters
    ----------
    f : ndarray
        (bins,) the spectra's uniform grid.
    p : ndarray
        (n, bins) the spectra.
    centres : ndarray
        (n, m) each spectrum's line centres, in ``f``'s unit.
    half_width : float or ndarray
        The backgrounds' half-widths, broadcast to (n, m).
    slip : float
        As :func:`line_windows`.
    bg : ndarray, optional
        (n, m) the backgrounds to use instead of reading them.

    Returns
    -------
    level, power, bg : ndarray
        Each (n, m): as :func:`line_windows`' for each row.

    Raises
    ------
    ValueError
        If a centre's band holds no bin of the spectrum.
    """
    f, p = np.asarray(f), np.asarray(p)
    centres, half_width, df, bins, width = _bands(f, centres, half_width, slip)
    far = width.max(axis=1) if bg is not None else np.maximum(width.max(axis=1),
                                                              half_width.max(axis=1))
    reach = np.ceil(far / df).astype(int) + 3  # each row's, as its own call's
    level, power = np.zeros(centres.shape), np.zeros(centres.shape)
    background = np.zeros(centres.shape) if bg is None else np.asarray(bg, float)
    for r in np.unique(reach):
        same = np.flatnonzero(reach == r)
        for rows in np.array_split(same, max(1, -(-same.size // ROWS_AT_ONCE))):
            c, w, b = centres[rows], width[rows], bins[rows]
            idx = np.rint((c - f[0]) / df).astype(int)[..., None] + np.arange(-r, r + 1)
            inside = (idx >= 0) & (idx < f.size)
            idx = np.clip(idx, 0, f.size - 1)
            dist = np.abs(f[idx] - c[..., None])
            power_at = np.take_along_axis(p[rows], idx.reshape(rows.size, -1),
                                          axis=1).reshape(idx.shape)
            band = inside & (dist <= w[..., None])
            if not band.any(axis=-1).all():
                raise ValueError(f"frequency {c[~band.any(axis=-1)][0]} is outside the "
                                 "spectrum")
            line = np.where(band, power_at, -np.inf).max(axis=-1)
            if bg is None:
                around = (inside & (dist <= half_width[rows][..., None])
                          & (dist > ((b + 1) * df)[..., None]))
                background[rows] = _row_medians(
                    power_at.reshape(-1, idx.shape[-1]),
                    around.reshape(-1, idx.shape[-1])).reshape(c.shape) + 1e-300
            at = background[rows]
            if slip:
                power[rows] = np.where(band, np.maximum(power_at - at[..., None], 0.0),
                                       0.0).sum(axis=-1)
            else:
                power[rows] = np.maximum(line - at, 0.0)
            level[rows] = 10 * np.log10(line / at)
    return level, power, background


def family_levels_rows(f, p, f0, fm, harmonics: int, slip: float = 0.0):
    """:func:`family_levels` of many spectra on one grid at once, the same numbers.

    ``p``: (n, bins); ``f0``, ``fm``: (n,) each spectrum's family line and modulation.
    Returns the levels (n, harmonics, 2) and excess line powers (n,) that
    :func:`family_levels` gives each row; rows that keep the same harmonics in the
    spectrum, with sidebands or without, are read together (:func:`line_windows_rows`).
    """
    p = np.asarray(p)
    f0, fm = np.asarray(f0, float), np.asarray(fm, float)
    n = p.shape[0]
    levels, excess = np.zeros((n, harmonics, 2)), np.zeros(n)
    h = np.arange(1, harmonics + 1)
    kept = h * f0[:, None] + fm[:, None] < f[-1]
    pattern = np.column_stack([kept, fm != 0])
    for key in np.unique(pattern, axis=0):
        rows = np.flatnonzero(np.all(pattern == key, axis=1))
        hk = h[key[:-1]]
        if not hk.size:
            continue  # no harmonic in the spectrum: 0 dB and no power, as family_levels
        centres = hk * f0[rows, None]
        half = 0.5 * f0[rows, None]
        level, power, bg = line_windows_rows(f, p[rows], centres, half, slip)
        levels[rows[:, None], hk - 1, 0] = levels[rows[:, None], hk - 1, 1] = level
        if key[-1]:
            m = fm[rows, None]
            above = line_windows_rows(f, p[rows], centres + m, half, slip, bg)[0]
            below = line_windows_rows(f, p[rows], np.abs(centres - m), half, slip, bg)[0]
            levels[rows[:, None], hk - 1, 1] = np.maximum(above, below)
        excess[rows] = power.sum(axis=1)
    return levels, excess


def family_features(records: Records, case: sim.Case, harmonics: int = 5,
                    slip: float = 0.0) -> dict:
    """Per-component family levels and the impulsiveness of each record (``slip``: as
    :func:`family_levels`).

    Returns
    -------
    dict
        ``levels``: (n, 3 components, 2 spectra, harmonics, 2) dB over the
        local background (line, strongest sideband); ``excess``: (n, 3)
        excess envelope power of each family [(rad/s)^2]; ``impulsive``:
        (n, 2) kurtosis and crest factor of the fluctuation; ``spectra``: the
        frequencies [Hz] and the (n, bins) envelope and power spectra they were read in;
        ``lines``: (n, 3) each family's first line [Hz]. A level is NaN where its
        background window (half the family's line, the line's bin and a bin beside it
        left out) holds no bin: a record too short to resolve that family.
    """
    x = analysis.fluctuation(records.signals)
    f, p_spec = analysis.power_spectrum(records.signals, records.fs)
    _, p_env = analysis.envelope_spectrum(records.signals, records.fs)
    n = len(records)
    levels = np.zeros((n, len(PARTS), 2, harmonics, 2))
    excess = np.zeros((n, 2, len(PARTS)))
    f0, fm = np.zeros((n, len(PARTS))), np.zeros((n, len(PARTS)))
    for i in range(n):
        freqs = carrier_frequencies(case, float(records.signals[i].mean()))
        for c, part in enumerate(PARTS):
            kind = f"localized_{part}"
            f0[i, c], fm[i, c] = freqs.for_fault(kind), freqs.modulation(kind)
    # every record's lines at once, spectrum by spectrum: family_levels' numbers, without
    # a call per record, part and spectrum
    for c in range(len(PARTS)):
        for s, p in enumerate((p_env, p_spec)):
            levels[:, c, s], excess[:, s, c] = family_levels_rows(f, p, f0[:, c], fm[:, c],
                                                                  harmonics, slip)
    sd = x.std(axis=1) + 1e-300
    impulsive = np.column_stack([scipy.stats.kurtosis(x, axis=1),
                                 np.abs(x).max(axis=1) / sd])
    return {"levels": levels, "excess": excess, "impulsive": impulsive,
            "spectra": (f, p_env, p_spec), "lines": f0}


class EnvelopeDiagnoser:
    """Envelope / spectrum family-energy diagnoser (see the module docstring).

    Parameters
    ----------
    case : sim.Case
        Gearbox and bearing of the records (its operating point is not used).
    harmonics : int
        Harmonics of each family used as features.
    C : float
        Inverse regularisation of the logistic models.
    threshold : {"f1", "accuracy"}
        What each kind's threshold maximises on the training split
        (:func:`models.base.best_threshold`).
    reference : bool
        Read each record against its healthy reference (``records.references``, schema-2
        files): each kind's summaries of the record beside their change from the
        reference's, as a classical alarm is set against its machine's healthy baseline.
    """

    def __init__(self, case: sim.Case, harmonics: int = 5, C: float = 0.3,
                 threshold: str = "f1", reference: bool = False):
        check_criterion(threshold)
        if not isinstance(reference, bool):
            raise ValueError(f"reference = {reference!r}: accepted true or false")
        self.case = case
        self.harmonics = harmonics
        self.C = C
        self.threshold = threshold
        self.reference = reference

    def _features(self, records: Records):
        per_kind, excess = self._summaries(records)
        if not self.reference:
            return per_kind, excess
        if records.references is None:
            raise ValueError("EnvelopeDiagnoser(reference=True) needs records.references, "
                             "each record's healthy reference: load a schema-2 file made "
                             "with dataset.reference=true with its references, or pass "
                             "reference=False")
        baseline, _ = self._summaries(Records(records.references, records.fs,
                                              records.operating, None))
        return [np.column_stack([x, x - b]) for x, b in zip(per_kind, baseline,
                                                            strict=True)], excess

    def _summaries(self, records: Records):
        """Each kind's summaries of the records' families, and their excess powers."""
        feats = family_features(records, self.case, self.harmonics)
        unresolved = ~np.isfinite(feats["levels"]).all(axis=(2, 3, 4))  # (n, parts)
        if unresolved.any():
            i, c = np.argwhere(unresolved)[0]
            df = feats["spectra"][0][1] - feats["spectra"][0][0]
            raise ValueError(
                f"EnvelopeDiagnoser: record {i}'s {PARTS[c]} family (line at "
                f"{feats['lines'][i, c]:.3g} Hz) has no background bin at the spectrum's "
                f"{df:.3g} Hz resolution (records of "
                f"{records.signals.shape[-1] / records.fs:.3g} s): accepted records long "
                f"enough that half the family's line spans 3 bins or more, about "
                f"{6 / feats['lines'][i, c]:.3g} s here")
        per_kind = []
        for kind in FAULT_KINDS:
            c = PARTS.index(part_of(kind))
            lv = feats["levels"][:, c]  # (n, spectrum, harmonic, line/sideband)
            # A few summaries, not every line: training splits are small.
            per_kind.append(np.column_stack([
                np.log10(feats["excess"][:, :, c] + 1e-30),
                lv[:, 0, :, 0].mean(axis=1), lv[:, 1, :, 0].mean(axis=1),
                lv[:, 0, 0, 0], lv[:, 1, 0, 0], feats["impulsive"]]))
        return per_kind, feats["excess"]

    def fit(self, records: Records, labels: dict) -> EnvelopeDiagnoser:
        """Learn each kind's model and threshold on a training split."""
        from sklearn.linear_model import LogisticRegression
        from sklearn.pipeline import make_pipeline
        from sklearn.preprocessing import StandardScaler

        kinds, _ = check_labels(records, labels)
        per_kind, _ = self._features(records)
        self.models_, self.thresholds_ = [], np.zeros(len(FAULT_KINDS))
        for k, features in enumerate(per_kind):
            truth = kinds[:, k]
            if truth.all() or not truth.any():
                self.models_.append(float(truth.all()))  # a constant answer
                self.thresholds_[k] = 0.5
                continue
            model = make_pipeline(StandardScaler(), LogisticRegression(
                C=self.C, class_weight="balanced", max_iter=2000))
            model.fit(features, truth)
            self.models_.append(model)
            self.thresholds_[k] = best_threshold(model.predict_proba(features)[:, 1], truth,
                                                 self.threshold)
        return self

    def predict(self, records: Records) -> Diagnosis:
        per_kind, excess = self._features(records)
        scores = np.column_stack([
            np.full(len(records), m) if isinstance(m, float) else m.predict_proba(x)[:, 1]
            for m, x in zip(self.models_, per_kind, strict=True)])
        present = scores > self.thresholds_
        weights = np.zeros_like(scores)
        for k, kind in enumerate(FAULT_KINDS):
            c = PARTS.index(part_of(kind))
            weights[:, k] = excess[:, 0, c] * scores[:, k]
        return Diagnosis(kinds=present, scores=scores,
                         contributions=normalize_contributions(weights, present))
