"""The CNN's label-free row at a new operating condition (``--cnn-adapt-healthy``), and
which rows are the CNN's.

Its validation thresholds and temperature carried to the test condition by the healthy
runs of the units there (:class:`models.learned.adaptation.HealthyShift`): each pair of
stored references of one unit at one condition read as a healthy run and its reference,
with noise at the row's SNR as every record gets. No fault label of the test condition
is read; the row stands apart from the CNN's own (a user's adaptation, not the recipe).
"""

from __future__ import annotations

import time

import numpy as np

from benchmarks.support.noise import noisy
from benchmarks.support.thresholds import calibrated
from models.base import Records
from models.learned.adaptation import HealthyShift, healthy_pairs
from models.metrics import evaluate

#: The healthy runs' noise: a stream of its own, after the fit (+3), test (+1) and
#: validation (+2) streams of ``--seed``.
NOISE_STREAM = 5


def healthy_runs(data: dict, rows, seed: int, runs_per_record: int = 1
                 ) -> tuple[Records, np.ndarray]:
    """The healthy runs among ``rows`` (positions into ``data``): each record's stored
    reference read against another record's of its unit and condition (or, for a network
    that averages ``runs_per_record`` runs, against that many of the group's others).
    Returns the records and, per run, the position whose reference it is."""
    runs, partners = healthy_pairs(np.asarray(rows), data["unit"][rows], data["operating"][rows],
                                   seed)
    references = data["references"][partners]
    if runs_per_record > 1:  # the partner's runs, never the run itself
        from datasets.healthy_reference import reference_runs

        references = data["references"][reference_runs(
            data["unit"], data["operating"], runs_per_record, rows=partners, exclude=runs)]
    return Records(signals=data["references"][runs], fs=data["fs"],
                   operating=data["operating"][runs], references=references,
                   units=np.asarray(data["unit"])[runs]), runs


def healthy_shift(cnn, data: dict, val, test, snr: float, seed: int, power) -> tuple:
    """The shift from the healthy runs at the validation records' conditions to those at
    the test records', read by ``cnn`` at ``snr``; and how many runs each side had.

    Raises
    ------
    ValueError
        A side with fewer than two healthy runs (no unit with two records at a condition).
    """
    scores, counts = [], []
    for rows in (val, test):
        records, runs = healthy_runs(data, rows, seed, int(getattr(cnn, "reference_runs", 1)))
        if len(runs) < 2:
            raise ValueError(f"--cnn-adapt-healthy: {len(runs)} healthy runs among "
                             f"{len(rows)} records (pairs of one unit at one condition); "
                             "accepted at least 2")
        records = noisy(records, snr, seed + NOISE_STREAM, runs, power(runs))
        scores.append(cnn.record_outputs(records)[0])
        counts.append(len(runs))
    return HealthyShift.of_scores(*scores), counts


def runs_of(method) -> int:
    """The healthy runs a method's records carry a record (a CNN's ``reference_runs``;
    every other method reads one reference)."""
    return int(getattr(method, "reference_runs", 1))


#: The rows of the CNN: its own, and its label-free adaptation (--cnn-adapt-healthy).
CNN_ROWS = ("cnn", "cnn_adapted")


def is_cnn_row(method: str) -> bool:
    """Whether a row is a CNN's: one of :data:`CNN_ROWS`, or another recipe's named
    ``cnn_...`` where runs are joined (``merge_results.py``'s ``cnn=cnn_reference``);
    each is paired against the strongest row that is not."""
    return method in CNN_ROWS or method.startswith("cnn_")


def adapted_row(cnn, row, records, data, val, val_scores, test, snr, args, label, power,
                right, predictions) -> dict:
    """The ``cnn_adapted`` row beside the CNN's ``row`` at one SNR: its scores of the test
    ``records`` carried to their condition by the healthy runs there
    (:func:`healthy_shift`), decided by the same thresholds, calibrated by the same
    temperature (fitted on validation). ``right`` and ``predictions``: the run's, given the
    row's per-record exact match and decisions."""
    from models.learned.training import diagnosis_of

    start = time.perf_counter()
    shift, (n_val, n_test) = healthy_shift(cnn, data, val, test, snr, args.seed, power)
    scores, contribution_logits = cnn.record_outputs(records)
    diagnosis = diagnosis_of(shift.probabilities(scores), contribution_logits,
                             cnn.thresholds_)
    seconds = (time.perf_counter() - start) / max(len(test), 1)
    scored = evaluate(diagnosis, data["kinds"][test], data["contributions"][test],
                      interaction=(data["interaction"][test] if "interaction" in data
                                   else None))
    right["cnn_adapted", snr] = np.all(np.asarray(diagnosis.kinds, bool)
                                       == np.asarray(data["kinds"][test], bool), axis=1)
    if predictions is not None:
        key = f"{label}/cnn_adapted/{snr:g}"
        predictions[f"{key}/scores"] = np.asarray(diagnosis.scores, np.float32)
        predictions[f"{key}/kinds"] = np.asarray(diagnosis.kinds, bool)
    calibration = None
    if row.get("calibration") is not None:  # the CNN's temperature, fitted on validation
        calibration = calibrated(val_scores, data, val, test, diagnosis, snr, args,
                                 f"{label}_adapted")
    print(f"  {label:9s} cnn_adapted SNR {snr:>5}: exact {scored['exact_match']:.3f} "
          f"macro-F1 {scored['macro_f1']:.3f} ({n_test} healthy runs at the test "
          f"condition, {n_val} at validation's)", flush=True)
    return {**row, "method": "cnn_adapted",
            **{k: scored[k] for k in ("exact_match", "macro_f1", "contribution_mae",
                                      "contribution_mae_right", "contribution_mae_wrong",
                                      "contribution_mae_compound", "by_compound",
                                      "per_kind")},
            "by_interaction": scored.get("by_interaction"),
            "seconds_per_record": row["seconds_per_record"] + seconds,
            "calibration": calibration, "threshold_check": None, "joint_check": None,
            "paired": None,
            "adaptation": {"from": "healthy runs: pairs of stored references of one unit "
                                   "at one condition", "fault_labels_read": "none at the "
                                   "test condition", "runs_validation": n_val,
                           "runs_test": n_test, **shift.as_dict()}}
