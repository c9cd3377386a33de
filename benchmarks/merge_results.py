"""One table and figure from the rows of several ``benchmarks/diagnosis.py`` runs.

``python benchmarks/merge_results.py --out DIR RUN/results.json[:METHOD,...] ...``

For methods run apart on the same test split: the CNN on one machine, the
baselines on another, or the baselines again with other options. Each file
gives its rows of the named methods (all of them without ``:``), in order.
Writes ``results.md``, ``results.json`` and ``accuracy_vs_snr.png`` into
``--out``, as ``diagnosis.py`` does; each row keeps its run's ``provenance``.
Refused, before anything is written: a row (split, method, SNR) given twice, a
split scored on different numbers of records or with different noise definitions in
two files (not one test split), and a method a file does not hold.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.support.report import figure, table  # noqa: E402


def merged_rows(sources) -> list[dict]:
    """The rows of ``(path, methods or None)`` pairs, checked to share their test splits.

    Raises
    ------
    ValueError
        A row given twice, a split of two sizes or two noise definitions, or a
        method missing from its file.
    """
    rows, seen, splits = [], set(), {}
    for path, methods in sources:
        file_rows = json.loads(Path(path).read_text())
        held = {r["method"] for r in file_rows}
        missing = sorted(set(methods or ()) - held)
        if missing:
            raise ValueError(f"{path}: no rows of {missing}; it holds {sorted(held)}")
        for r in file_rows:
            if methods is not None and r["method"] not in methods:
                continue
            key = (r["split"], r["method"], r["snr_db"])
            if key in seen:
                raise ValueError(f"{path}: the row {key} is given twice; name the methods "
                                 "to take from each file (FILE:METHOD,...)")
            seen.add(key)
            scored = (r["n_test"], r.get("noise_on", "record"), r.get("scored_on", "test"))
            if splits.setdefault(r["split"], scored) != scored:
                raise ValueError(
                    f"{path}: the {r['split']} split is scored on (records, noise on, "
                    f"split) = {scored}, elsewhere on {splits[r['split']]}: accepted rows "
                    "of one test split, one noise definition")
            rows.append(r)
    return rows


def parse_source(text: str) -> tuple[str, set | None]:
    """``FILE`` or ``FILE:METHOD,...`` -> (file, methods or None)."""
    path, _, methods = text.partition(":")
    return path, (set(methods.split(",")) if methods else None)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sources", nargs="+", metavar="FILE[:METHOD,...]",
                        help="results.json of a diagnosis.py run, and the methods to take")
    parser.add_argument("--out", required=True, help="directory of the merged table")
    args = parser.parse_args(argv)
    sources = [parse_source(s) for s in args.sources]
    for path, _ in sources:
        if not Path(path).is_file():
            parser.error(f"{path}: no such file (a diagnosis.py run's results.json)")
    try:
        rows = merged_rows(sources)
    except ValueError as err:
        parser.error(str(err))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    text = table(rows)
    (out / "results.md").write_text(text + "\n")
    (out / "results.json").write_text(json.dumps(rows, indent=1, default=str))
    figure(rows, out / "accuracy_vs_snr.png")
    print(text + f"\n\ntable: {out / 'results.md'}; figure: {out / 'accuracy_vs_snr.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
