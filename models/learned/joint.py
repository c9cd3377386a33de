"""The compound set decided jointly from the six per-kind presence scores (issue 39).

Per-kind thresholds decide each kind alone, so they cannot use what the kinds' scores
say together: that compounds hold at most three faults, that some kinds co-occur more
than others, that a strong score of one kind drags another's up. :class:`JointDecision`
reads the six scores' logits and picks one of the compound classes seen in fitting by a
multinomial logistic regression (:class:`sklearn.linear_model.LogisticRegression`): its
intercepts learn the classes' frequencies, its weights how each kind's score speaks for
each class. It is fitted on validation scores, never on the records it then decides;
:func:`joint_check` says, on validation alone, whether it beats per-kind thresholds.
"""

from __future__ import annotations

import numpy as np

from datasets.labels import N_KINDS

EPS = 1e-6
"""Scores are clipped to [EPS, 1 - EPS] before their logit."""


def class_ids(kinds: np.ndarray) -> np.ndarray:
    """Compound class ids of ``(n, 6)`` presence flags (bit k: kind k)."""
    return (np.asarray(kinds, np.int64) << np.arange(N_KINDS)).sum(axis=1)


def kinds_of(class_id: np.ndarray) -> np.ndarray:
    """``(n, 6)`` presence flags of compound class ids."""
    return ((np.asarray(class_id, np.int64)[:, None] >> np.arange(N_KINDS)) & 1).astype(bool)


def _features(scores: np.ndarray) -> np.ndarray:
    p = np.clip(np.asarray(scores, np.float64), EPS, 1.0 - EPS)
    if p.ndim != 2 or p.shape[1] != N_KINDS:
        raise ValueError(f"scores of shape {p.shape}: accepted (n_records, {N_KINDS})")
    return np.log(p / (1.0 - p))


class JointDecision:
    """A multinomial logistic regression from the six scores' logits to a compound class.

    Parameters
    ----------
    C : float
        Inverse regularisation strength (> 0), sklearn's.

    Attributes
    ----------
    classes_ : ndarray
        The compound class ids seen in fitting: the only ones it decides.
    """

    def __init__(self, C: float = 1.0):
        if not C > 0:
            raise ValueError(f"C = {C!r}: accepted > 0")
        self.C = float(C)

    def fit(self, scores, kinds) -> JointDecision:
        """Fit on records' presence scores ``(n, 6)`` and true flags ``(n, 6)``."""
        from sklearn.linear_model import LogisticRegression

        x, y = _features(scores), class_ids(kinds)
        self.classes_ = np.unique(y)
        if self.classes_.size == 1:  # one class seen: it is the decision
            self.model_ = None
            return self
        self.model_ = LogisticRegression(C=self.C, max_iter=2000).fit(x, y)
        return self

    def decide(self, scores) -> np.ndarray:
        """The presence flags ``(n, 6)`` of the most probable class of each record."""
        x = _features(scores)
        if self.model_ is None:
            return kinds_of(np.full(len(x), self.classes_[0]))
        return kinds_of(self.model_.predict(x))


def joint_check(val_scores, val_kinds, val_units, criterion: str = "accuracy",
                seed: int = 0) -> dict:
    """Does the joint decision beat per-kind thresholds, on validation alone?

    The validation records are halved by unit as
    :func:`benchmarks.support.thresholds.threshold_check` halves them (the same seed,
    the same halves); on each half both are fitted (the thresholds by ``criterion``,
    :func:`models.learned.training.tuned_thresholds`) and scored on the other half.

    Returns
    -------
    dict
        ``exact_match``: ``joint`` and ``thresholds`` -> the held-out exact match, the two
        halves' mean; ``best``: the higher (``thresholds`` on a tie); ``criterion``.
    """
    from .training import tuned_thresholds

    scores, kinds = np.asarray(val_scores, np.float64), np.asarray(val_kinds, bool)
    units = np.unique(val_units)
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    first = np.isin(val_units, rng.permutation(units)[: units.size // 2])
    if units.size < 2:  # one unit: halves of its records
        first = rng.permutation(len(scores)) < len(scores) // 2
    halves = (first, ~first)
    held = {"joint": [], "thresholds": []}
    for fit, score in (halves, halves[::-1]):
        joint = JointDecision().fit(scores[fit], kinds[fit])
        held["joint"].append(float(np.mean(np.all(joint.decide(scores[score])
                                                  == kinds[score], axis=1))))
        t = tuned_thresholds(scores[fit], kinds[fit], criterion)
        held["thresholds"].append(float(np.mean(np.all((scores[score] > t) == kinds[score],
                                                       axis=1))))
    out = {name: float(np.mean(v)) for name, v in held.items()}
    best = "joint" if out["joint"] > out["thresholds"] else "thresholds"
    return {"exact_match": out, "best": best, "criterion": criterion}
