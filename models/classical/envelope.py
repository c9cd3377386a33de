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


def family_levels(f, p, f0: float, fm: float, harmonics: int):
    """Levels [dB over the local background] of a family's lines and strongest sidebands
    in one spectrum ``(f, p)``, (harmonics, 2), and its excess line power; harmonics
    beyond the spectrum stay 0 dB. ``f0``: the family's line [Hz or orders]; ``fm``: its
    modulation (0: no sidebands)."""
    levels = np.zeros((harmonics, 2))
    excess = 0.0
    for h in range(1, harmonics + 1):
        centre = h * f0
        if centre + fm >= f[-1]:
            continue
        bg = analysis.background_level(f, p, centre, 0.5 * f0) + 1e-300
        line = analysis.line_level(f, p, centre)[0]
        side = max(analysis.line_level(f, p, centre + fm)[0],
                   analysis.line_level(f, p, abs(centre - fm))[0]) if fm else line
        levels[h - 1] = 10 * np.log10([line / bg, side / bg])
        excess += max(line - bg, 0.0)
    return levels, excess


def family_features(records: Records, case: sim.Case, harmonics: int = 5) -> dict:
    """Per-component family levels and the impulsiveness of each record.

    Returns
    -------
    dict
        ``levels``: (n, 3 components, 2 spectra, harmonics, 2) dB over the
        local background (line, strongest sideband); ``excess``: (n, 3)
        excess envelope power of each family [(rad/s)^2]; ``impulsive``:
        (n, 2) kurtosis and crest factor of the fluctuation.
    """
    x = analysis.fluctuation(records.signals)
    f, p_spec = analysis.power_spectrum(records.signals, records.fs)
    _, p_env = analysis.envelope_spectrum(records.signals, records.fs)
    n = len(records)
    levels = np.zeros((n, len(PARTS), 2, harmonics, 2))
    excess = np.zeros((n, 2, len(PARTS)))
    for i in range(n):
        freqs = carrier_frequencies(case, float(records.signals[i].mean()))
        for c, part in enumerate(PARTS):
            kind = f"localized_{part}"
            f0, fm = freqs.for_fault(kind), freqs.modulation(kind)
            for s, p in enumerate((p_env[i], p_spec[i])):
                levels[i, c, s], excess[i, s, c] = family_levels(f, p, f0, fm, harmonics)
    sd = x.std(axis=1) + 1e-300
    impulsive = np.column_stack([scipy.stats.kurtosis(x, axis=1),
                                 np.abs(x).max(axis=1) / sd])
    return {"levels": levels, "excess": excess, "impulsive": impulsive}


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
