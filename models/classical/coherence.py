"""The seed paper's method as a diagnoser: coherence with single-fault signatures.

For a record at operating condition (rpm, torque), the model simulates the
healthy gearbox and each fault kind alone at that condition, from the same
start as every record (:class:`ModelReferences`, cached per condition). The
record's fault-induced part, its IAS minus the healthy reference, is compared
with each kind's reference part by the band-mean magnitude-squared coherence
gamma_k, computed by :func:`sim.analysis.fault_contributions`, the function
the dataset generator uses for its contribution labels. A kind is judged
present when gamma_k exceeds a threshold learned on the training split (the
F1-best one), and the contributions are the gamma_k of the present kinds,
normalized to sum to one.

Two options make it fit for records that vary as real machines do (schema 2):

- ``orders``: a waviness kind's signature at each of several orders, gamma_k the
  largest of its coherences, so that a dataset drawing orders 6 to 12 is met by a
  signature of the record's own order, not of order 8 alone (the ball's waviness only
  at even orders: an odd one does not excite the races);
- ``record_references``: the record's fault-induced part taken against its own healthy
  reference (``Records.references``: its unit at its condition) instead of the nominal
  gearbox's healthy run, so that unit-to-unit variation is not read as a fault.
"""

from __future__ import annotations

import numpy as np

import sim
from sim import FAULT_KINDS
from sim.analysis import fault_contributions

from ..base import (
    Diagnosis,
    Records,
    best_threshold,
    check_criterion,
    check_labels,
    normalize_contributions,
)

REFERENCE_FAULTS = {
    "distributed_inner": dict(order=8, amplitude=2e-6),
    "distributed_outer": dict(order=8, amplitude=2e-6),
    "distributed_ball": dict(order=8, amplitude=2e-6),
    "localized_inner": dict(width=1e-3, depth=20e-6),
    "localized_outer": dict(width=1e-3, depth=20e-6),
    "localized_ball": dict(width=1e-3, depth=20e-6),
}
"""Severity of each kind's reference signature (mid-range of the default dataset)."""
DATASET_ORDERS = tuple(range(6, 13))
"""The waviness orders the default dataset draws (``dataset.severity.waviness_order``)."""


def signature_faults(orders=None, faults=None) -> list[tuple[str, dict]]:
    """(kind, Fault keyword arguments) of every signature: ``faults``
    (:data:`REFERENCE_FAULTS` by default), a waviness kind once per order of ``orders``
    (its own order when None), the ball's at even orders only."""
    faults = REFERENCE_FAULTS if faults is None else faults
    out = []
    for kind in FAULT_KINDS:
        spec = faults[kind]
        if orders is None or "order" not in spec:
            out.append((kind, dict(spec)))
            continue
        own = [o for o in orders if kind != "distributed_ball" or o % 2 == 0]
        if not own:
            raise ValueError(f"orders = {list(orders)}: {kind} needs an even order")
        out += [(kind, {**spec, "order": int(o)}) for o in own]
    return out


class ModelReferences:
    """Healthy and single-fault records simulated at a condition, cached.

    Parameters
    ----------
    case : sim.Case
        Gearbox, bearing and signal settings of the records.
    faults : dict, optional
        Kind -> Fault keyword arguments; :data:`REFERENCE_FAULTS` by default.
    orders : sequence of int, optional
        Waviness orders of the waviness kinds' signatures (see :func:`signature_faults`);
        ``faults``' own order when None.
    """

    def __init__(self, case: sim.Case, faults: dict | None = None, orders=None):
        self.case = case
        self.faults = dict(REFERENCE_FAULTS if faults is None else faults)
        self.signatures = signature_faults(orders, self.faults)
        self.kinds = [kind for kind, _ in self.signatures]
        """The kind of each signature, in their order."""
        self._cache: dict = {}

    def __call__(self, rpm: float, torque: float) -> tuple[np.ndarray, list[np.ndarray]]:
        """(healthy record, one record per signature, :attr:`kinds`) at a condition.

        The signatures of several cases are integrated together (:func:`sim.simulate_batch`,
        the same records as one at a time).
        """
        key = (float(rpm), float(torque))
        if key not in self._cache:
            case = sim.Case(gearbox=self.case.gearbox, bearing=self.case.bearing,
                            signal=self.case.signal,
                            operating=sim.Operating(input_speed_rpm=key[0], load_torque=key[1]),
                            name=f"reference {key[0]:g} rpm {key[1]:g} N m")
            cases = [case] + [case.with_faults(sim.Fault(kind, **spec))
                              for kind, spec in self.signatures]
            results = sim.simulate_batch(cases)
            for result in results:
                if isinstance(result, Exception):
                    raise result
            self._cache[key] = (results[0].carrier_ias, [r.carrier_ias for r in results[1:]])
        return self._cache[key]


class CoherenceDiagnoser:
    """Coherence baseline (see the module docstring).

    Parameters
    ----------
    case : sim.Case
        Gearbox, bearing and signal settings of the records.
    references : callable, optional
        (rpm, torque) -> (healthy, singles); :class:`ModelReferences` by default.
    nperseg : int
        Welch segment length of the coherence.
    band : (float, float)
        Band averaged over [Hz].
    threshold : {"f1", "accuracy"}
        What each kind's threshold maximises on the training split
        (:func:`models.base.best_threshold`).
    orders : sequence of int, optional
        Waviness orders of the signatures (:class:`ModelReferences`); with the
        default ``references`` only. None: order 8 alone, the seed paper's one
        signature per kind.
    record_references : bool
        Take each record's fault-induced part against its own healthy reference
        (``Records.references``) instead of the model's healthy run at its condition.
    """

    def __init__(self, case: sim.Case, references=None, nperseg: int = 1024,
                 band: tuple[float, float] = (0.0, 1000.0), threshold: str = "f1",
                 orders=None, record_references: bool = False):
        check_criterion(threshold)
        if orders is not None:
            signature_faults(orders)  # refused here, before any work
        self.case = case
        self.references = references
        self.nperseg = nperseg
        self.band = band
        self.threshold = threshold
        self.orders = orders
        self.record_references = record_references
        self.row_store = None
        """A :class:`models.classical.row_store.RowStore` that keeps each record's
        coherences on disk for the next run over the same records (with the model's
        own references only), or None."""
        self._model_references = references is None

    def _refs(self):
        if self.references is None:
            self.references = ModelReferences(self.case, orders=self.orders)
        return self.references

    def coherences(self, records: Records) -> np.ndarray:
        """gamma_k of every record against every kind's signature, (n, 6); with
        :attr:`row_store`, each record's read from it where another run stored it."""
        self._check(records)
        if self.row_store is None or not self._model_references:
            return self._coherences(records)
        settings = repr((type(self).__name__, self.case.to_dict(), self.nperseg,
                         tuple(self.band), None if self.orders is None else
                         [int(o) for o in self.orders], self.record_references,
                         REFERENCE_FAULTS))
        gamma, _ = self.row_store.read(settings, records,
                                       lambda some: (self._coherences(some), {}))
        return gamma.reshape(len(records), len(FAULT_KINDS))

    def _check(self, records: Records) -> None:
        if records.operating is None:
            raise ValueError("the coherence baseline needs each record's operating condition: "
                             "Records.operating is None")
        expected = round(self.case.signal.duration * self.case.signal.fs)
        if records.signals.shape[1] != expected or records.fs != self.case.signal.fs:
            raise ValueError(
                f"records of {records.signals.shape[1]} samples at {records.fs} Hz: accepted "
                f"{expected} samples at {self.case.signal.fs} Hz, as the references are made")
        if self.record_references and records.references is None:
            raise ValueError("record_references=True needs each record's healthy reference: "
                             "Records.references is None (load_arrays(..., references=True) "
                             "of a schema-2 file made with dataset.reference)")

    def _coherences(self, records: Records) -> np.ndarray:
        refs = self._refs()
        kinds = getattr(refs, "kinds", list(FAULT_KINDS))  # a signature's kind
        column = np.array([FAULT_KINDS.index(k) for k in kinds])
        gamma = np.zeros((len(records), len(FAULT_KINDS)))
        for i, (x, (rpm, torque)) in enumerate(zip(records.signals, records.operating,
                                                   strict=True)):
            healthy, singles = refs(rpm, torque)
            if self.record_references:
                # The record against its own unit's healthy run, each signature against
                # the model's: both are then the faults' parts alone.
                x = x - records.references[i] + healthy
            _, g = fault_contributions(x, singles, healthy, records.fs,
                                       nperseg=self.nperseg, band=self.band)
            np.maximum.at(gamma[i], column, g)  # a kind: its best-matching signature
        return gamma

    def fit(self, records: Records, labels: dict) -> CoherenceDiagnoser:
        """Learn each kind's coherence threshold on a training split."""
        kinds, _ = check_labels(records, labels)
        gamma = self.coherences(records)
        self.thresholds_ = np.array([best_threshold(gamma[:, k], kinds[:, k], self.threshold)
                                     for k in range(len(FAULT_KINDS))])
        return self

    def predict(self, records: Records) -> Diagnosis:
        gamma = self.coherences(records)
        present = gamma > self.thresholds_
        return Diagnosis(kinds=present, scores=np.clip(gamma, 0.0, 1.0),
                         contributions=normalize_contributions(gamma, present))
