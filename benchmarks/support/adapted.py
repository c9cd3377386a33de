"""The CNN's label-free row at a new operating condition (``--cnn-adapt-healthy``).

Its validation thresholds and temperature carried to the test condition by the healthy
runs of the units there (:class:`models.learned.adaptation.HealthyShift`): each pair of
stored references of one unit at one condition read as a healthy run and its reference,
with noise at the row's SNR as every record gets. No fault label of the test condition
is read; the row stands apart from the CNN's own (a user's adaptation, not the recipe).
"""

from __future__ import annotations

import numpy as np

from benchmarks.support.noise import noisy
from models.base import Records
from models.learned.adaptation import HealthyShift, healthy_pairs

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
