"""The noise the benchmark adds to the records it scores.

:func:`noisy` gives records with white noise at an SNR, each record id always the same
noise (:func:`datasets.features.add_noise`, seeded per record and stream), its healthy
reference, where it carries one, noise of the same power from a stream of its own;
:func:`fluctuation_power` is what the SNR is set on by default. Used by
``benchmarks/diagnosis.py`` (each method's fit, validation and test records, each from a
stream of its own) and the experiments that read records as the benchmark does.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from datasets.features import add_noise
from models.base import Records


def fluctuation_power(signals) -> np.ndarray:
    """Each row's fluctuation power, mean((x - mean x)^2) [(rad/s)^2]: what
    :func:`datasets.features.add_noise` sets the SNR on by default."""
    x = np.asarray(signals, dtype=float)
    return np.mean((x - x.mean(axis=-1, keepdims=True)) ** 2, axis=-1)


def noisy(records: Records, snr_db: float, seed: int, ids, powers=None) -> Records:
    """The records with noise at an SNR; record id i always gets the same noise.

    ``powers``: (n,) what the SNR is set on for each record [(rad/s)^2]
    (:class:`datasets.noise_floor.NoiseFloor`, or the references'); None: each record's
    own fluctuation power. A record's healthy reference, where the records carry one,
    gets noise of the same power from a stream of its own: it is measured by the same
    sensor; with k runs a record (3-D references), the first gets that stream and each
    other run one of its own.
    """
    if math.isinf(snr_db):
        return records
    powers = fluctuation_power(records.signals) if powers is None else np.asarray(powers)
    signals = np.stack([add_noise(x, snr_db, np.random.default_rng([seed, int(i)]), power)
                        for x, i, power in zip(records.signals, ids, powers, strict=True)])
    references = None
    if records.references is not None and records.references.ndim == 3:  # k runs each
        references = np.stack([np.stack([
            add_noise(x, snr_db, np.random.default_rng([seed, int(i), 1, *([m] if m else [])]),
                      power) for m, x in enumerate(runs)])
            for runs, i, power in zip(records.references, ids, powers, strict=True)])
    elif records.references is not None:
        references = np.stack([
            add_noise(x, snr_db, np.random.default_rng([seed, int(i), 1]), power)
            for x, i, power in zip(records.references, ids, powers, strict=True)])
    return dataclasses.replace(records, signals=signals, references=references)
