"""A network's decisions carried to a new operating condition by healthy runs alone.

A checkpoint's per-kind thresholds and temperature are set on validation records at
the conditions it was chosen at. Above the training speeds every record's scores move,
and those settings no longer sit where they did. A plant at a new condition has what no
fault label gives it: its units' healthy runs there (the file's stored references).
:class:`HealthyShift` maps each kind's logits so that healthy runs at the new condition
get the median and spread that healthy runs have at the validation condition; the
validation thresholds and temperature then apply unchanged. No fault label at the new
condition is read.

A healthy run is read as the network reads any record, against a healthy reference of
its own: :func:`healthy_pairs` pairs each record's reference with another record's
reference of the same unit at the same condition (two healthy realisations, as a
healthy record and its reference are).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import expit, logit

from models.learned.calibration import EPS


def _logits(scores) -> np.ndarray:
    return logit(np.clip(np.asarray(scores, np.float64), EPS, 1.0 - EPS))


def _center_and_scale(z: np.ndarray, name: str) -> tuple[np.ndarray, np.ndarray]:
    if z.ndim != 2 or len(z) < 2:
        raise ValueError(f"{name} has shape {z.shape}: accepted (n >= 2, kinds) logits of "
                         "healthy runs")
    if not np.all(np.isfinite(z)):
        raise ValueError(f"{name} holds non-finite logits")
    q25, center, q75 = np.percentile(z, [25, 50, 75], axis=0)
    # a kind whose healthy logits do not spread keeps its scale (a shift alone)
    return center, np.where(q75 - q25 > 1e-9, q75 - q25, np.nan)


@dataclass(frozen=True)
class HealthyShift:
    """Per kind, the affine map of logits that puts healthy runs at the target condition
    where healthy runs stand at the source condition (median and interquartile range).

    ``apply(z) = (z - target_center) * source_scale / target_scale + source_center``; a
    kind whose interquartile range is 0 on either side is only shifted.
    """

    source_center: np.ndarray
    source_scale: np.ndarray
    target_center: np.ndarray
    target_scale: np.ndarray

    @classmethod
    def fit(cls, source_logits, target_logits) -> HealthyShift:
        """From healthy runs' logits (n, kinds) at the source (validation) condition and
        at the target (test) condition.

        Raises
        ------
        ValueError
            Fewer than two runs on a side, other numbers of kinds, non-finite logits.
        """
        s = np.asarray(source_logits, np.float64)
        t = np.asarray(target_logits, np.float64)
        source = _center_and_scale(s, "source_logits")
        target = _center_and_scale(t, "target_logits")
        if s.shape[1] != t.shape[1]:
            raise ValueError(f"source_logits has {s.shape[1]} kinds and target_logits "
                             f"{t.shape[1]}: accepted the same kinds")
        return cls(*source, *target)

    @classmethod
    def of_scores(cls, source_scores, target_scores) -> HealthyShift:
        """:meth:`fit` on presence probabilities (their clipped logits)."""
        return cls.fit(_logits(source_scores), _logits(target_scores))

    def ratio(self) -> np.ndarray:
        """Each kind's source over target spread (1 where either is 0)."""
        r = self.source_scale / self.target_scale
        return np.where(np.isfinite(r), r, 1.0)

    def apply(self, logits) -> np.ndarray:
        z = np.asarray(logits, np.float64)
        return (z - self.target_center) * self.ratio() + self.source_center

    def probabilities(self, scores) -> np.ndarray:
        """Presence probabilities (n, kinds) at the target condition, carried over."""
        return expit(self.apply(_logits(scores)))

    def as_dict(self) -> dict:
        return {"source_center": self.source_center.tolist(),
                "target_center": self.target_center.tolist(),
                "scale_ratio": self.ratio().tolist()}


def healthy_pairs(ids, units, conditions, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Pairs of records of one unit at one condition, for reading healthy runs.

    Parameters
    ----------
    ids : array_like
        (n,) record ids.
    units : array_like
        (n,) each record's unit.
    conditions : array_like
        (n, k) each record's operating condition (e.g. speed [rpm], load [N m]).
    seed : int
        Which partner each record gets, within its group.

    Returns
    -------
    runs, references : ndarray
        Record ids: ``runs[m]``'s reference is read as a healthy run against
        ``references[m]``'s reference, another record of its unit and condition. Every
        record of a group of two or more is a run once; a record alone in its group is
        left out.
    """
    ids = np.asarray(ids)
    units = np.asarray(units)
    conditions = np.asarray(conditions, np.float64).reshape(len(ids), -1)
    if units.shape != ids.shape:
        raise ValueError(f"units has shape {units.shape}: accepted {ids.shape} like ids")
    keys = np.column_stack([units.astype(np.float64), conditions])
    _, group = np.unique(keys, axis=0, return_inverse=True)
    rng = np.random.default_rng(seed)
    runs, references = [], []
    for g in range(group.max() + 1 if len(ids) else 0):
        members = ids[group.ravel() == g]
        if len(members) < 2:
            continue
        members = rng.permutation(members)
        runs.append(members)
        references.append(np.roll(members, 1))  # a cycle: never a run's own
    if not runs:
        return np.zeros(0, ids.dtype), np.zeros(0, ids.dtype)
    return np.concatenate(runs), np.concatenate(references)
