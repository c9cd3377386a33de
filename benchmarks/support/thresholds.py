"""The CNN's thresholds and probabilities as the benchmark scores them: the calibration of
its presence scores at each SNR, the threshold criterion checked on validation alone, and
the criterion each row records. Used by ``benchmarks/diagnosis.py``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np


def calibrated(val_scores, data, val, test, diagnosis, snr, args, label) -> dict:
    """The CNN's presence probabilities' calibration at one SNR: a temperature fitted on
    ``val_scores``, its scores of its run's validation records ``val`` (noise of their own
    stream, read as scored, as its thresholds were tuned on), the expected
    calibration error and Brier score on the test records before and after
    (:func:`models.learned.calibration.calibration_report`), and a reliability diagram beside the
    results (``--out``). The thresholded kinds are left as they were: a temperature is
    monotone, so it changes no ranking."""
    from models.learned.calibration import (
        apply_temperature,
        calibration_report,
        reliability_diagram,
    )

    report = calibration_report(val_scores, data["kinds"][val], diagnosis.scores,
                                data["kinds"][test])
    out = getattr(args, "out", None)
    if out is not None:
        level = "clean" if math.isinf(snr) else f"{snr:g} dB"
        reliability_diagram(diagnosis.scores, data["kinds"][test],
                            Path(out) / f"reliability_{label}_{level.replace(' ', '')}.png",
                            title=f"CNN, {label} split, {level}",
                            after=apply_temperature(diagnosis.scores, report["temperature"]),
                            temperature=report["temperature"])
    print(f"  {label:9s} cnn       SNR {snr:>5}: ECE {report['ece']['before']:.3f} -> "
          f"{report['ece']['after']:.3f} at T = {report['temperature']:.3g} (fitted on "
          f"{len(val)} validation records)", flush=True)
    return report


def threshold_check(val_scores, val_kinds, val_units, seed: int = 0) -> dict:
    """The threshold criterion confirmed on validation alone: each criterion's thresholds
    (:func:`models.learned.training.tuned_thresholds`) fitted on one half of the
    validation records and scored (exact match) on the other half, and the other way
    round; the halves split by unit (each unit's records on one side), so that neither
    half's thresholds see the other's units.

    Returns
    -------
    dict
        ``exact_match``: criterion -> the held-out exact match, the two halves' mean;
        ``best``: the criterion that scores higher (the first of ``accuracy``, ``f1``
        on a tie); ``halves``: the two halves' record counts.
    """
    from models.learned.training import tuned_thresholds

    scores, kinds = np.asarray(val_scores), np.asarray(val_kinds, bool)
    units = np.unique(val_units)
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    first = np.isin(val_units, rng.permutation(units)[: units.size // 2])
    halves = (first, ~first)
    if units.size < 2:  # one unit: halves of its records
        first = rng.permutation(len(scores)) < len(scores) // 2
        halves = (first, ~first)
    out = {}
    for criterion in ("accuracy", "f1"):
        held_out = []
        for fit, score in (halves, halves[::-1]):
            t = tuned_thresholds(scores[fit], kinds[fit], criterion)
            held_out.append(float(np.mean(np.all((scores[score] > t) == kinds[score],
                                                 axis=1))))
        out[criterion] = float(np.mean(held_out))
    return {"exact_match": out, "best": max(out, key=out.get),
            "halves": [int(halves[0].sum()), int(halves[1].sum())]}


def threshold_criterion(name, checkpoints, tune_on, args) -> str:
    """What a method's thresholds maximise in this run (``--threshold`` where it sets them)."""
    if name != "cnn" or (checkpoints and tune_on is not None):
        return args.threshold
    return "f1, set by train.py" if checkpoints else "f1, set by CNNDiagnoser.fit"
