"""Scores of a diagnosis against the truth, on sklearn.metrics."""

from __future__ import annotations

import numpy as np
from sklearn import metrics

from sim import FAULT_KINDS, PARTS

from .base import KIND_BITS, Diagnosis

SAME_PART_PAIRS = tuple((f"distributed_{part}", f"localized_{part}") for part in PARTS)
"""A waviness and a spall of the same part: their lines fall on the same orders
(an inner-race waviness's on the inner-race ball-pass harmonics, where the spall's
impacts are), so each hides the other more than any other pair does."""


def same_part_compound(kinds) -> np.ndarray:
    """(n,) bool: the records that hold a waviness and a spall of the same part.

    Parameters
    ----------
    kinds : array_like
        (n, 6) multi-hot kinds, in the order of sim.FAULT_KINDS.
    """
    kinds = np.asarray(kinds).astype(bool)
    index = {kind: k for k, kind in enumerate(FAULT_KINDS)}
    return np.logical_or.reduce([kinds[:, index[a]] & kinds[:, index[b]]
                                 for a, b in SAME_PART_PAIRS])


INTERACTING = 0.1
"""The interaction (``labels/interaction``) from which a compound's faults count as
interacting: more than a tenth of its fault response's energy is what the sum of the
faults' own responses does not explain."""


DETECTION = 0.9
"""The detection rate each kind's false-alarm rate is read at (the schema-2.1
benchmark's definition: "each kind's false-alarm rate at 90 % detection")."""


def false_alarm_at(truth, scores, detection: float = DETECTION) -> float:
    """The false-alarm rate at the lowest threshold whose detection rate reaches
    ``detection`` (:func:`sklearn.metrics.roc_curve`'s operating points)."""
    fpr, tpr, _ = metrics.roc_curve(truth, scores, drop_intermediate=False)
    return float(fpr[np.searchsorted(tpr, detection - 1e-12)])


def evaluate(diagnosis: Diagnosis, kinds_true, contributions_true=None,
             interaction=None) -> dict:
    """Exact-match accuracy of the compound type, macro-F1, per-kind scores, MAE.

    Parameters
    ----------
    diagnosis : Diagnosis
        Predictions for n records.
    kinds_true : array_like
        (n, 6) multi-hot truth.
    contributions_true : array_like, optional
        (n, 6) true contributions; the MAE is over the kinds truly present, in
        the records that carry contribution labels (no NaN).
    interaction : array_like, optional
        (n,) each record's interaction residual (``labels/interaction``):
        how much of a compound's fault response the sum of its faults' own
        responses leaves unexplained, as a fraction of its energy.

    Returns
    -------
    dict
        ``exact_match`` (compound class right), ``macro_f1`` (over the six
        kinds), ``per_kind`` {kind: precision, recall, f1, auroc, brier (the mean
        squared error of the scores as probabilities), brier_skill (1 - brier over
        the base rate's, ``rate (1 - rate)`` of always answering the kind's share of
        the records), false_alarm_at_detection (the share of records without the
        kind flagged at the lowest threshold that detects :data:`DETECTION` of those
        with it)}, ``brier`` (over the kinds) and its ``brier_skill`` (against the
        kinds' base rates together), and
        ``contribution_mae`` (NaN without truth or without present kinds), also
        split into ``contribution_mae_right`` and ``contribution_mae_wrong``,
        over the records whose compound class is right and over the others
        (how much of the MAE is the detection's); ``by_compound``: the number
        of records and the exact match among those holding a waviness and a
        spall of the same part (``same_part``, :func:`same_part_compound`) and
        among the others (``other``; exact match NaN where there are none).
        ``contribution_mae_compound``: the MAE over the records of two faults or
        more only, where a share is more than which kinds are present (a single
        fault's is 1). With ``interaction``, ``by_interaction``: that MAE and
        the number of such records where the faults superpose (interaction
        below :data:`INTERACTING`) and where they interact (at or above it),
        the error where shares cannot say all of the response.
    """
    truth = np.asarray(kinds_true).astype(bool)
    pred = np.asarray(diagnosis.kinds).astype(bool)
    if truth.shape != pred.shape:
        raise ValueError(f"kinds_true has shape {truth.shape}: accepted {pred.shape}")
    true_class = (truth * KIND_BITS).sum(axis=1)
    out = {"exact_match": float(metrics.accuracy_score(true_class, diagnosis.class_id)),
           "macro_f1": float(metrics.f1_score(truth, pred, average="macro", zero_division=0)),
           "per_kind": {}}
    for k, kind in enumerate(FAULT_KINDS):
        p, r, f, _ = metrics.precision_recall_fscore_support(
            truth[:, k], pred[:, k], average="binary", zero_division=0)
        both = len(np.unique(truth[:, k])) == 2
        scores = np.asarray(diagnosis.scores[:, k], float)
        auc = metrics.roc_auc_score(truth[:, k], scores) if both else np.nan
        brier = float(metrics.brier_score_loss(truth[:, k], scores)) if truth.size else np.nan
        rate = float(truth[:, k].mean()) if truth.size else np.nan
        out["per_kind"][kind] = {
            "precision": float(p), "recall": float(r), "f1": float(f), "auroc": float(auc),
            "brier": brier,
            "brier_skill": 1 - brier / (rate * (1 - rate)) if both else np.nan,
            "false_alarm_at_detection": (false_alarm_at(truth[:, k], scores, DETECTION)
                                         if both else np.nan)}
    kinds = out["per_kind"].values()
    out["brier"] = float(np.mean([v["brier"] for v in kinds]))
    reference = sum(float(truth[:, k].mean() * (1 - truth[:, k].mean()))
                    for k in range(truth.shape[1])) if truth.size else 0.0
    out["brier_skill"] = (1 - out["brier"] * truth.shape[1] / reference if reference > 0
                          else np.nan)
    right = true_class == diagnosis.class_id
    same_part = same_part_compound(truth)
    out["by_compound"] = {name: {"records": int(rows.sum()),
                                 "exact_match": float(right[rows].mean()) if rows.any()
                                 else np.nan}
                          for name, rows in (("same_part", same_part), ("other", ~same_part))}
    compound = truth.sum(axis=1) >= 2

    def mae(rows) -> float:
        if contributions_true is None:
            return np.nan
        c_true = np.asarray(contributions_true, float)
        # Records without contribution labels (NaN, e.g. contributions: false) are left out.
        mask = truth & np.isfinite(c_true).all(axis=1, keepdims=True) & rows[:, None]
        if not mask.any():
            return np.nan
        return float(metrics.mean_absolute_error(
            c_true[mask], np.asarray(diagnosis.contributions)[mask]))

    for key, rows in (("contribution_mae", np.ones_like(right)),
                      ("contribution_mae_right", right), ("contribution_mae_wrong", ~right),
                      ("contribution_mae_compound", compound)):
        out[key] = mae(rows)
    if interaction is not None:
        interaction = np.asarray(interaction, float)
        if interaction.shape != right.shape:
            raise ValueError(f"interaction has shape {interaction.shape}: accepted "
                             f"{right.shape}, one per record")
        groups = (("superposing", compound & (interaction < INTERACTING)),
                  ("interacting", compound & (interaction >= INTERACTING)))
        out["by_interaction"] = {name: {"records": int(rows.sum()), "contribution_mae":
                                        mae(rows)} for name, rows in groups}
    return out


def mcnemar_exact(right_a, right_b) -> dict:
    """McNemar's exact test of two classifiers scored on the same records.

    ``right_a``, ``right_b``: (n,) whether each classifier got each record right (the
    exact match). Only the discordant records inform the test: ``a_only`` (a right, b
    wrong) and ``b_only``; under the hypothesis that both are as often right, a_only is
    binomial(a_only + b_only, 1/2), and the two-sided p-value is
    :func:`scipy.stats.binomtest`'s. With no discordant record the p-value is 1.

    Returns
    -------
    dict
        ``a_only``, ``b_only`` (int) and ``p_value`` (float).
    """
    import scipy.stats

    a, b = np.asarray(right_a, bool), np.asarray(right_b, bool)
    if a.shape != b.shape or a.ndim != 1:
        raise ValueError(f"right_a {a.shape} and right_b {b.shape}: accepted two (n,) arrays "
                         "of the same records")
    a_only, b_only = int(np.sum(a & ~b)), int(np.sum(~a & b))
    p = 1.0 if a_only + b_only == 0 else float(
        scipy.stats.binomtest(a_only, a_only + b_only, 0.5).pvalue)
    return {"a_only": a_only, "b_only": b_only, "p_value": p}
