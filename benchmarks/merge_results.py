"""One table and figure from the rows of several ``benchmarks/diagnosis.py`` runs.

``python benchmarks/merge_results.py --out DIR RUN/results.json[:METHOD[=NAME],...] ...``

For methods run apart on the same test split: the CNN on one machine, the
baselines on another, or the baselines again with other options. Each file
gives its rows of the named methods (all of them without ``:``), in order;
``METHOD=NAME`` gives its rows another method's name in the table (two recipes of
the CNN side by side: ``cnn=cnn_reference``).
Writes ``results.md``, ``results.json`` and ``accuracy_vs_snr.png`` into
``--out``, as ``diagnosis.py`` does; each row keeps its run's ``provenance``.
Refused, before anything is written: a row (split, method, SNR) given twice, a
split scored on different numbers of records or with different noise definitions in
two files (not one test split), and a method a file does not hold.

Where every file has its ``predictions.npz`` beside its ``results.json`` (the test
records' ids, truth and each method's decisions), those of the rows taken are joined
into ``--out``'s ``predictions.npz``, two files whose split holds other records are
refused, and each CNN row's ``"paired"`` McNemar test is made again against the
strongest method of the merged rows at its SNR, record by record, as
``diagnosis.py`` makes it within one run.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from benchmarks.support.adapted import is_cnn_row  # noqa: E402
from benchmarks.support.report import figure, table  # noqa: E402
from models.metrics import mcnemar_exact  # noqa: E402


def merged_rows(sources) -> list[dict]:
    """The rows of ``(path, methods or None)`` pairs, checked to share their test splits;
    ``methods``: each method taken and the name its rows take (itself, or another).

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
            named = methods[r["method"]] if methods is not None else r["method"]
            r = {**r, "method": named, "_method": r["method"]}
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
            rows.append({**r, "_from": path})
    return rows


def _predictions_of(path) -> Path:
    return Path(path).with_name("predictions.npz")


def merged_predictions(sources, rows) -> dict | None:
    """The ``predictions.npz`` entries of the rows taken from each of ``sources``, or
    None where a file has none beside it.

    Raises
    ------
    ValueError
        Two files whose split holds other test records, or other truth.
    """
    files = [_predictions_of(path) for path, _ in sources]
    if not all(f.is_file() for f in files):
        return None
    merged = {}
    for (path, _), file in zip(sources, files, strict=True):
        with np.load(file) as saved:
            held = dict(saved)
        for key in [k for k in held if k.endswith(("/record", "/truth"))]:
            if key in merged and not np.array_equal(merged[key], held[key]):
                raise ValueError(f"{file}: its {key} differs from another file's: accepted "
                                 "runs on one test split")
            merged[key] = held[key]
        for r in rows:
            if r["_from"] != path:
                continue
            prefix = f"{r['split']}/{r['_method']}/{r['snr_db']:g}/"
            named = f"{r['split']}/{r['method']}/{r['snr_db']:g}/"
            merged.update({named + k[len(prefix):]: v for k, v in held.items()
                           if k.startswith(prefix)})
    return merged


def paired_again(rows, predictions) -> None:
    """Each CNN row's McNemar test against the strongest other row at its SNR, from
    the merged per-record decisions (a row without them keeps what its run said)."""
    def right(r):
        truth = predictions.get(f"{r['split']}/truth")
        kinds = predictions.get(f"{r['split']}/{r['method']}/{r['snr_db']:g}/kinds")
        return None if truth is None or kinds is None else np.all(kinds == truth, axis=1)

    for row in rows:
        others = [r for r in rows if not is_cnn_row(r["method"])
                  and r["split"] == row["split"] and r["snr_db"] == row["snr_db"]]
        if not is_cnn_row(row["method"]) or not others:
            continue
        best = max(others, key=lambda r: r["exact_match"])
        a, b = right(row), right(best)
        if a is not None and b is not None:
            row["paired"] = {"against": best["method"], "test": "McNemar, exact",
                             **mcnemar_exact(a, b)}


def parse_source(text: str) -> tuple[str, dict | None]:
    """``FILE`` or ``FILE:METHOD[=NAME],...`` -> (file, {method: its name here} or None)."""
    path, _, methods = text.partition(":")
    if not methods:
        return path, None
    named = [m.partition("=") for m in methods.split(",")]
    return path, {method: name or method for method, _, name in named}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sources", nargs="+", metavar="FILE[:METHOD[=NAME],...]",
                        help="results.json of a diagnosis.py run, the methods to take and "
                             "the names they take here")
    parser.add_argument("--out", required=True, help="directory of the merged table")
    args = parser.parse_args(argv)
    sources = [parse_source(s) for s in args.sources]
    for path, _ in sources:
        if not Path(path).is_file():
            parser.error(f"{path}: no such file (a diagnosis.py run's results.json)")
    try:
        rows = merged_rows(sources)
        predictions = merged_predictions(sources, rows)
    except ValueError as err:
        parser.error(str(err))
    if predictions is not None:
        paired_again(rows, predictions)
    for r in rows:
        del r["_from"], r["_method"]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if predictions is not None:
        np.savez_compressed(out / "predictions.npz", **predictions)
    text = table(rows)
    (out / "results.md").write_text(text + "\n")
    (out / "results.json").write_text(json.dumps(rows, indent=1, default=str))
    figure(rows, out / "accuracy_vs_snr.png")
    print(text + f"\n\ntable: {out / 'results.md'}; figure: {out / 'accuracy_vs_snr.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
