"""A training run's ``metrics.csv``: one row per epoch, written as the run goes.

``train.py`` appends a row after each epoch (flushed, so a killed run keeps every whole
row), truncates it to the resumed epoch on resume, and reads it back for its figures;
``benchmarks/learning_curve.py`` reads it for each point. Torch-free.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

METRIC_COLUMNS = ("epoch", "train_loss", "train_bce", "train_contribution", "val_loss",
                  "val_bce", "val_contribution", "val_exact_match", "val_macro_f1",
                  "val_contribution_mae", "lr", "seconds")
"""The columns of every run; a run may add its own (each validation SNR's)."""


class MetricsCSV:
    """metrics.csv, one row per epoch, flushed each epoch (truncated on resume)."""

    def __init__(self, path: Path, keep_epochs: int = 0, extra: tuple = ()):
        self.path = path
        self.columns = (*METRIC_COLUMNS, *extra)  # extra: e.g. each validation SNR's
        rows = []
        if keep_epochs and path.exists():
            with open(path, newline="") as fh:
                # A run killed mid-write leaves a partial last row: only whole ones count.
                rows = [r for r in csv.DictReader(fh)
                        if None not in r.values() and r["epoch"].isdigit()
                        and int(r["epoch"]) <= keep_epochs]
        with open(path, "w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=self.columns, extrasaction="ignore")
            writer.writeheader()
            writer.writerows(rows)

    def append(self, row: dict) -> None:
        with open(self.path, "a", newline="") as fh:
            csv.DictWriter(fh, fieldnames=self.columns, extrasaction="ignore").writerow(
                {k: row.get(k, "") for k in self.columns})


def read_metrics(path) -> list[dict]:
    """metrics.csv as a list of dicts of floats."""
    with open(path, newline="") as fh:
        return [{k: float(v) if v not in ("", None) else math.nan for k, v in r.items()}
                for r in csv.DictReader(fh)]
