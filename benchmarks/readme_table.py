"""The README's results table, made from the run of record's folds.

``python benchmarks/readme_table.py docs/benchmark/v3/folds/results.json``

Prints the table the README shows (``tests/test_published_tables.py`` checks that the
README holds it, line for line): one line per method, the exact match split by unit at
each SNR of the noise axis as the mean ± standard deviation over the folds
(``benchmarks/seed_spread.py --over folds``), the contribution MAE clean, the exact match
above the training speeds (the split by operating condition: one run, clean) and the
milliseconds a record takes (the median over the SNRs of the folds' means). The best
figure of each column among the methods of record is bold; the label-free adaptation
at the test speed (``cnn_adapted``) fills only its own column, in italics, as a row that
is not the record's.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.seed_spread import cell  # noqa: E402

#: Each method's line, in the table's order (methods the rows lack are left out).
LABELS = {
    "cnn": "1D-CNN, the recipe of record (`experiment=benchmark_v3`)",
    "cnn_reference": "1D-CNN, schema 2.0's recipe (`experiment=benchmark_schema2_1`)",
    "spectrum_trees": "gradient-boosted trees on the CNN's residual spectrum",
    "trees": "gradient-boosted trees on the fault families' line levels",
    "envelope": "envelope analysis against the reference",
    "coherence": "coherence (the seed paper's method)",
    "cnn_adapted": "*1D-CNN re-set at the test speed from its healthy runs (no label)*",
}
ADAPTED = "cnn_adapted"


def _rows_of(rows, split, method):
    return {r["snr_db"]: r for r in rows if r["split"] == split and r["method"] == method}


def readme_table(rows) -> str:
    """The table's markdown from ``seed_spread.py --over folds`` rows.

    Raises
    ------
    ValueError
        Rows without the split by unit's clean figures of any method.
    """
    snrs = sorted({r["snr_db"] for r in rows if r["split"] == "unit"}, key=lambda s: -s)
    if math.inf not in snrs:
        raise ValueError("no clean row split by unit: accepted seed_spread.py --over folds "
                         "rows of the run of record")
    methods = [m for m in LABELS if any(r["method"] == m for r in rows)]
    heading = ["clean" if math.isinf(s) else f"{s:g} dB" for s in snrs]
    lines = ["| method | " + " | ".join(heading) + " | contribution MAE, clean | "
             "above the training speeds, clean | ms / record |",
             "|---|" + "---:|" * (len(snrs) + 3)]
    columns = {}  # column -> {method: value}, to bold the best of the methods of record

    def value(method, column, figure, lower=False):
        if figure is None or math.isnan(figure["mean"]):
            return "-"
        if method != ADAPTED:
            columns.setdefault(column, {})[method] = (-1 if lower else 1) * figure["mean"]
        return cell(figure)

    table = {}
    for method in methods:
        unit = _rows_of(rows, "unit", method)
        operating = _rows_of(rows, "operating", method)
        cells = [value(method, s, unit[s]["exact_match"] if s in unit else None) for s in snrs]
        cells.append(value(method, "mae", unit[math.inf]["contribution_mae"]
                           if math.inf in unit else None, lower=True))
        cells.append(value(method, "operating", operating[math.inf]["exact_match"]
                           if math.inf in operating else None))
        seconds = [np.mean(r["seconds_per_record"]["values"]) for r in unit.values()]
        cells.append(f"{1e3 * float(np.median(seconds)):.0f}" if seconds else "-")
        table[method] = cells
    keys = [*snrs, "mae", "operating"]
    for method in methods:
        cells = table[method]
        for i, key in enumerate(keys):
            scores = columns.get(key, {})
            if method in scores and scores[method] == max(scores.values()) and len(scores) > 1:
                cells[i] = f"**{cells[i]}**"
        if method == ADAPTED:
            cells = [c if c == "-" else f"*{c}*" for c in cells]
        lines.append(f"| {LABELS[method]} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", help="the run of record's folds (seed_spread.py --over "
                        "folds), e.g. docs/benchmark/v3/folds/results.json")
    args = parser.parse_args(argv)
    path = Path(args.results)
    if not path.is_file():
        parser.error(f"{path}: no such file")
    try:
        print(readme_table(json.loads(path.read_text())))
    except ValueError as err:
        parser.error(str(err))
    return 0


if __name__ == "__main__":
    sys.exit(main())
