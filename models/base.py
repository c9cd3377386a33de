"""The one face every diagnoser has, the CNN and the classical baselines alike.

As in scikit-learn: ``__init__`` stores its arguments, ``fit(records, labels)``
learns on a training split and returns self (learned attributes end in
``_``), ``predict(records)`` returns a :class:`Diagnosis`. One benchmark loop
then serves every method.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from datasets.labels import N_KINDS

KIND_BITS = 1 << np.arange(N_KINDS)


@dataclass(frozen=True)
class Records:
    """What a diagnoser sees of a batch of records.

    Attributes
    ----------
    signals : ndarray
        (n, n_samples) carrier IAS [rad/s] (nominal speed plus fluctuation).
    fs : float
        Sampling rate [Hz].
    operating : ndarray or None
        (n, 2) input speed [rpm] and load torque [N m] of each record, where
        known (the coherence baseline needs it).
    references : ndarray or None
        (n, n_samples) healthy reference IAS [rad/s] of each record (its unit, its
        condition), where known: schema-2 files store one per record
        (``datasets.store.load_arrays(path, rows, references=True)``). Or (n, k,
        n_samples): k healthy runs of each record's unit at its condition, its own
        reference first (:meth:`from_arrays` with ``runs``), for a network that
        averages them (``data.reference_runs``); every other reader takes 2-D.
    units : ndarray or None
        (n,) integer id of the gearbox unit each record was made on, where known
        (schema 2's ``unit`` column): a diagnoser that holds records out of its own
        training split to set thresholds holds out whole units, as the benchmark's
        split by unit does.
    """

    signals: np.ndarray
    fs: float
    operating: np.ndarray | None = None
    references: np.ndarray | None = None
    units: np.ndarray | None = None

    def __post_init__(self) -> None:
        signals = np.asarray(self.signals, dtype=float)
        if signals.ndim != 2 or signals.shape[1] < 64:
            raise ValueError(f"signals has shape {signals.shape}: accepted (n, n_samples) "
                             "with n_samples >= 64")
        if not np.all(np.isfinite(signals)):
            raise ValueError("signals holds non-finite values")
        if not (np.isscalar(self.fs) and self.fs > 0):
            raise ValueError(f"fs = {self.fs!r}: accepted a sampling rate > 0 Hz")
        object.__setattr__(self, "signals", signals)
        if self.operating is not None:
            op = np.asarray(self.operating, dtype=float)
            if op.shape != (signals.shape[0], 2):
                raise ValueError(f"operating has shape {op.shape}: accepted "
                                 f"({signals.shape[0]}, 2), [rpm, N m] per record")
            object.__setattr__(self, "operating", op)
        if self.references is not None:
            ref = np.asarray(self.references, dtype=float)
            if ref.shape != signals.shape and not (
                    ref.ndim == 3 and ref.shape[0] == signals.shape[0]
                    and ref.shape[2] == signals.shape[1] and ref.shape[1] >= 1):
                raise ValueError(f"references has shape {ref.shape}: accepted {signals.shape} "
                                 "like signals, one healthy reference per record, or "
                                 f"({signals.shape[0]}, k, {signals.shape[1]}), k runs each")
            if not np.all(np.isfinite(ref)):
                raise ValueError("references holds non-finite values")
            object.__setattr__(self, "references", ref)
        if self.units is not None:
            units = np.asarray(self.units)
            if units.shape != (signals.shape[0],) or not np.issubdtype(units.dtype,
                                                                        np.integer):
                raise ValueError(f"units has shape {units.shape} and dtype {units.dtype}: "
                                 f"accepted ({signals.shape[0]},) integers, one unit id per "
                                 "record")
            object.__setattr__(self, "units", units)

    def __len__(self) -> int:
        return self.signals.shape[0]

    def subset(self, rows) -> Records:
        """The records of ``rows`` (indices or a boolean mask), operating conditions,
        references and units kept."""
        rows = np.asarray(rows)

        def of(values):
            return None if values is None else values[rows]

        return Records(self.signals[rows], self.fs, of(self.operating), of(self.references),
                       of(self.units))

    @classmethod
    def from_arrays(cls, arrays: dict, rows=None, runs: int | None = None) -> Records:
        """From :func:`datasets.store.load_arrays` output (optionally a subset of rows);
        the references and units too where the arrays hold them (``references=True``;
        a schema-2 file's ``unit``). ``runs`` k > 1: each record's references are k
        healthy runs of its unit at its condition among the arrays' records, its own
        first (:func:`datasets.healthy_reference.reference_runs`)."""
        sel = slice(None) if rows is None else np.asarray(rows)
        references, units = arrays.get("references"), arrays.get("unit")
        if runs is not None and runs > 1 and references is not None:
            from datasets.healthy_reference import reference_runs

            positions = np.arange(len(arrays["signals"]))[sel]
            references = references[reference_runs(arrays["unit"], arrays["operating"], runs,
                                                   rows=positions)]
        elif references is not None:
            references = references[sel]
        return cls(signals=arrays["signals"][sel], fs=arrays["fs"],
                   operating=arrays["operating"][sel], references=references,
                   units=None if units is None else np.asarray(units)[sel])


@dataclass(frozen=True)
class Diagnosis:
    """A diagnoser's answer for a batch of records.

    Attributes
    ----------
    kinds : ndarray
        (n, 6) bool, the fault kinds judged present (order of sim.FAULT_KINDS).
    scores : ndarray
        (n, 6) float in [0, 1], the confidence that each kind is present.
    contributions : ndarray
        (n, 6) float, each kind's estimated contribution (0 where absent,
        summing to 1 over the present kinds).
    """

    kinds: np.ndarray
    scores: np.ndarray
    contributions: np.ndarray

    @property
    def class_id(self) -> np.ndarray:
        """Compound class of each record (datasets.labels' fixed bit table)."""
        return (np.asarray(self.kinds, dtype=np.int64) * KIND_BITS).sum(axis=1)


def normalize_contributions(weights: np.ndarray, present: np.ndarray) -> np.ndarray:
    """Weights restricted to the present kinds and scaled to sum to 1 per record."""
    w = np.where(present, np.clip(weights, 0.0, None), 0.0)
    total = w.sum(axis=1, keepdims=True)
    equal = present / np.maximum(present.sum(axis=1, keepdims=True), 1)
    return np.where(total > 0, w / np.where(total > 0, total, 1.0), equal)


def check_labels(records: Records, labels: dict) -> tuple[np.ndarray, np.ndarray]:
    """The (kinds, contributions) of a training split, checked against the records."""
    kinds = np.asarray(labels["kinds"]).astype(bool)
    contributions = np.asarray(labels.get("contributions", np.zeros(kinds.shape)), float)
    if kinds.shape != (len(records), N_KINDS):
        raise ValueError(f"labels['kinds'] has shape {kinds.shape}: accepted "
                         f"({len(records)}, {N_KINDS})")
    return kinds, np.nan_to_num(contributions)


THRESHOLD_CRITERIA = ("f1", "accuracy")
"""What :func:`best_threshold` maximises on a training split, per kind."""


def check_criterion(criterion: str) -> None:
    """Raise ValueError unless ``criterion`` is one of :data:`THRESHOLD_CRITERIA`."""
    if criterion not in THRESHOLD_CRITERIA:
        raise ValueError(f"threshold criterion {criterion!r}: accepted one of "
                         f"{THRESHOLD_CRITERIA}")


def best_threshold(scores: np.ndarray, truth: np.ndarray, criterion: str = "f1") -> float:
    """The score threshold that maximises F1, or accuracy, on a training split.

    ``criterion="f1"`` uses sklearn.metrics.precision_recall_curve;
    ``"accuracy"`` (the share of records judged right on this kind) uses
    sklearn.metrics.roc_curve. Where a diagnoser reads a kind poorly the two
    differ most: the F1-best threshold then calls the kind present in most
    records, the accuracy-best one in few, and a record is right in the
    compound-type exact match only when every kind is. The threshold is then
    moved from the lowest accepted score to the middle of the gap below it, so
    that records like the training split's borderline positives are not lost
    on the test split. With one class only in the split, the threshold puts
    every record on that side. A record is judged positive when its score
    exceeds the threshold.
    """
    from sklearn.metrics import precision_recall_curve, roc_curve

    check_criterion(criterion)
    truth = np.asarray(truth, dtype=bool)
    if truth.all():
        return float(np.min(scores)) - 1e-12
    if not truth.any():
        return float(np.max(scores)) + 1e-12
    scores = np.asarray(scores, dtype=float)
    if criterion == "f1":
        precision, recall, thresholds = precision_recall_curve(truth, scores)
        f1 = 2 * precision * recall / np.maximum(precision + recall, 1e-12)
        accept = thresholds[np.argmax(f1[:-1])]  # positive when score >= accept
    else:
        fpr, tpr, thresholds = roc_curve(truth, scores, drop_intermediate=False)
        right = tpr * truth.sum() + (1 - fpr) * (~truth).sum()
        accept = thresholds[np.argmax(right)]  # the first, +inf: none positive
        if not np.isfinite(accept):
            return float(np.max(scores)) + 1e-12
    below = scores[scores < accept]
    return float(0.5 * (accept + below.max())) if below.size else float(accept) - 1e-12
