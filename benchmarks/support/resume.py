"""``benchmarks/diagnosis.py --resume``: a run stopped midway goes on where it stopped.

Every row is on disk as soon as it is scored (``results.json``), with its test records'
decisions (``predictions.npz``) and, from the run's start, the options it was run with
(``args.json``). A resumed run checks that it is given the same options, keeps each row
already scored (split, method, SNR) as it is, and scores only the others: each SNR's fit
and noise are seeded on their own, so the rows come out as an uninterrupted run's would.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

#: Options that do not change what a run scores.
NOT_COMPARED = ("resume", "readings_store")


def options(args) -> dict:
    """The run's options as ``args.json`` holds them (JSON types)."""
    return json.loads(json.dumps({k: v for k, v in sorted(vars(args).items())
                                  if k not in NOT_COMPARED}, default=str))


def write_options(out: Path, args) -> None:
    (out / "args.json").write_text(json.dumps(options(args), indent=1))


def scored_so_far(out: Path, args) -> tuple[dict, dict]:
    """The rows already scored in ``out`` by a run of the same options, keyed by
    (split, method, SNR), and its predictions.

    Raises
    ------
    ValueError
        Nothing to resume in ``out``, or a run of other options (named).
    """
    saved = out / "args.json"
    if not saved.is_file():
        raise ValueError(f"--resume: {out} holds no args.json (no run of this command to "
                         "go on with): accepted the --out of a run stopped midway")
    before, now = json.loads(saved.read_text()), options(args)
    differ = sorted(k for k in set(before) | set(now) if before.get(k) != now.get(k))
    if differ:
        shown = ", ".join(f"--{k.replace('_', '-')} {before.get(k)!r} there, {now.get(k)!r} "
                          "here" for k in differ[:4])
        raise ValueError(f"--resume: {out} was run with other options ({shown}): accepted "
                         "the same options")
    rows = json.loads((out / "results.json").read_text()) \
        if (out / "results.json").is_file() else []
    predictions = {}
    if (out / "predictions.npz").is_file():
        with np.load(out / "predictions.npz") as held:
            predictions = dict(held)
    done = {}
    for row in rows:
        key = f"{row['split']}/{row['method']}/{row['snr_db']:g}/kinds"
        if key in predictions:  # a row whose decisions were saved with it
            row.pop("paired", None)  # made again once its split is whole
            done[row["split"], row["method"], float(row["snr_db"])] = row
    return done, predictions
