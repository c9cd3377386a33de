"""The benchmark's rows over several seeds or folds: each figure as its mean and its spread.

``python benchmarks/seed_spread.py --out DIR RUN_SEED0/results.json RUN_SEED1/results.json``

Each file is one ``benchmarks/diagnosis.py`` run of the same benchmark with
another seed (a CNN trained with another split and initialisation, the
baselines fitted on that run's split). A row (split, method, SNR) is joined
over the files that hold it (the split by operating condition may be run for
one seed only: its test speeds do not depend on the seed); its figures are
given as the mean and the half-range, (max - min) / 2, over those seeds,
beside their own values.
Writes ``results.md``, ``results.json`` and ``accuracy_vs_snr.png`` (exact
match against SNR, one panel per split, bars over the seeds) into ``--out``;
each row's ``provenance`` is the commit it was joined at and, under ``seeds``, the
provenance of the row of each seed that holds it.
Refused, before anything is written: fewer than two files, a file with none
of the first's rows, and files whose rows set the noise on different powers.

``--over folds``: the files are the folds of one split (schema 2.1's 5 folds by
unit, docs/benchmark/DEFINITION_2_1.md), each figure the mean and the sample
standard deviation (ddof=1) over the runs holding the row; each row records
``"over": "folds"`` and their number under ``runs`` (its provenance: each run's
row's, under ``runs``) instead of ``seeds``. Refused besides: a results.json
without its run's ``predictions.npz`` beside it, or whose test record ids
(``<split>/record``) are not its rows' ``n_test``, and two runs whose test records
of a split (other than by operating condition, which one run may hold) intersect.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.diagnosis import commit_state  # noqa: E402
from benchmarks.support.report import (  # noqa: E402
    snr_cell,
    snr_heading,
    split_panels,
    split_title,
)

FIGURES = ("exact_match", "macro_f1", "mean_auroc", "contribution_mae",
           "contribution_mae_compound", "ece_after", "seconds_per_record")
"""The figures joined over seeds (``mean_auroc``: over the six kinds; ``ece_after``:
the CNN's expected calibration error after temperature scaling)."""


def figures_of(row) -> dict:
    """The :data:`FIGURES` of one ``diagnosis.py`` row (NaN where the row has none)."""
    aurocs = [k["auroc"] for k in row["per_kind"].values() if not math.isnan(k["auroc"])]
    calibration = row.get("calibration")
    return {"exact_match": row["exact_match"], "macro_f1": row["macro_f1"],
            "mean_auroc": float(np.mean(aurocs)) if aurocs else math.nan,
            "contribution_mae": row["contribution_mae"],
            "contribution_mae_compound": row.get("contribution_mae_compound", math.nan),
            "ece_after": calibration["ece"]["after"] if calibration else math.nan,
            "seconds_per_record": row["seconds_per_record"]}


def spread_rows(runs, over: str = "seeds") -> list[dict]:
    """Rows joined over ``runs`` (lists of ``diagnosis.py`` rows, one per seed, or per
    fold with ``over="folds"``: the spread the standard deviation, ddof=1).

    Raises
    ------
    ValueError
        Fewer than two runs, a run sharing no row with the first, or runs of
        different noise.
    """
    if len(runs) < 2:
        raise ValueError(f"{len(runs)} run(s): accepted two or more, one per {over[:-1]}")
    keyed = [{(r["split"], r["method"], r["snr_db"]): r for r in rows} for rows in runs]
    noise = {r.get("noise_on") for rows in runs for r in rows}
    if len(noise) > 1:
        raise ValueError(f"the runs set the noise on {sorted(map(str, noise))}: accepted "
                         "runs of one noise definition")
    for k, run in enumerate(keyed[1:], start=1):
        if not set(run) & set(keyed[0]):
            raise ValueError(f"run {k} shares no row (split, method, SNR) with run 0: "
                             f"accepted runs of the same benchmark, one per {over[:-1]}")
    keys = list(dict.fromkeys(key for run in keyed for key in run))
    out = []
    for key in keys:
        holding = [run[key] for run in keyed if key in run]
        values = [figures_of(r) for r in holding]
        named = "seeds" if over == "seeds" else "runs"
        row = {"split": key[0], "method": key[1], "snr_db": key[2],
               "noise_on": runs[0][0].get("noise_on"),
               **({} if over == "seeds" else {"over": over}), named: len(holding),
               "n_test": [r["n_test"] for r in holding],
               "provenance": {named: [r.get("provenance") for r in holding]}}
        for name in FIGURES:
            v = np.array([f[name] for f in values], float)
            finite = v[np.isfinite(v)]
            spread = (float(np.ptp(finite) / 2) if finite.size else math.nan) \
                if over == "seeds" else \
                (float(np.std(finite, ddof=1)) if finite.size > 1 else math.nan)
            row[name] = {"mean": float(finite.mean()) if finite.size else math.nan,
                         "spread": spread, "values": v.tolist()}
        out.append(row)
    return out


def refuse_shared_tests(paths, runs) -> None:
    """Raises ValueError where a results.json in ``paths`` has no ``predictions.npz``
    beside it, where its ``<split>/record`` ids are not as many as its rows' ``n_test``,
    or where two runs' test records of a split intersect (the split by operating
    condition aside: one run holds it)."""
    held = {}  # split -> [(predictions.npz, its test record ids)]
    for path, rows in zip(paths, runs, strict=True):
        npz = Path(path).with_name("predictions.npz")
        if not npz.is_file():
            raise ValueError(f"{npz}: missing (--over folds reads each run's test record "
                             f"ids beside its results.json, {path})")
        with np.load(npz) as saved:
            for split in dict.fromkeys(r["split"] for r in rows if r["split"] != "operating"):
                key, n_test = f"{split}/record", {r["n_test"] for r in rows
                                                  if r["split"] == split}
                ids = saved[key] if key in saved.files else None
                if ids is None or n_test != {len(ids)}:
                    raise ValueError(f"{npz}: {key} {'missing' if ids is None else len(ids)}"
                                     f", its run's rows test {sorted(n_test)} records: not "
                                     "the predictions of the results.json beside it")
                for other, theirs in held.get(split, []):
                    shared = np.intersect1d(ids, theirs)
                    if shared.size:
                        raise ValueError(f"{other} and {npz} share {shared.size} test "
                                         f"records of the split by {split}: accepted folds "
                                         "whose test units are disjoint")
                held.setdefault(split, []).append((npz, ids))


def runs_of(row) -> int:
    """How many runs hold a joined row (``seeds``, or ``runs`` over folds)."""
    return row["runs"] if "runs" in row else row["seeds"]


def over_folds(rows) -> bool:
    return bool(rows) and rows[0].get("over") == "folds"


def cell(figure: dict, digits: int = 3) -> str:
    """``mean ± spread`` of one figure (the value alone from one seed), ``-`` where it has
    none."""
    if math.isnan(figure["mean"]):
        return "-"
    if len(figure["values"]) == 1:
        return f"{figure['mean']:.{digits}f}"
    return f"{figure['mean']:.{digits}f} ± {figure['spread']:.{digits}f}"


def table(rows) -> str:
    count = max((runs_of(r) for r in rows), default=0)
    lines = [f"| split | method | {snr_heading(rows)} | exact match | macro-F1 | mean AUROC | "
             "contribution MAE | MAE, compounds | ECE, scaled | ms / record |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        ms = {k: (np.asarray(v) * 1e3).tolist() for k, v in r["seconds_per_record"].items()}
        lines.append(f"| {r['split']} | {r['method']} | {snr_cell(r)} | "
                     f"{cell(r['exact_match'])} | {cell(r['macro_f1'])} | "
                     f"{cell(r['mean_auroc'])} | {cell(r['contribution_mae'])} | "
                     f"{cell(r['contribution_mae_compound'])} | {cell(r['ece_after'])} | "
                     f"{cell(ms, 1)} |")
    lines += ["", f"Mean ± standard deviation over {count} folds (disjoint test units); "
              "a figure without a deviation is one run's." if over_folds(rows) else
              f"Mean ± half-range over {count} seeds (each its own split and "
              "initialisation); a figure without a range is one seed's."]
    return "\n".join(lines)


def figure(rows, path: Path) -> None:
    """Exact match against SNR, one panel per split, a bar over the seeds (or folds) at
    each point."""
    import matplotlib.pyplot as plt

    splits = list(dict.fromkeys(r["split"] for r in rows))
    fig, axes = split_panels(splits)
    folds = over_folds(rows)
    for ax, split in zip(axes, splits, strict=True):
        count = max(runs_of(r) for r in rows if r["split"] == split)
        for name in dict.fromkeys(r["method"] for r in rows if r["split"] == split):
            mine = [r for r in rows if r["method"] == name and r["split"] == split]
            finite = sorted(((r["snr_db"], r["exact_match"]) for r in mine
                             if not math.isinf(r["snr_db"])), key=lambda p: p[0])
            clean = [r["exact_match"] for r in mine if math.isinf(r["snr_db"])]
            seeds = max(runs_of(r) for r in mine)
            bars = ax.errorbar([s for s, _ in finite], [f["mean"] for _, f in finite],
                               yerr=[f["spread"] for _, f in finite], fmt="o-", capsize=3,
                               label=f"{name}, {seeds} {'folds' if folds else 'seeds'}"
                               if seeds > 1 else name)
            if clean:
                color = bars.lines[0].get_color()
                mean, spread = clean[0]["mean"], clean[0]["spread"]
                ax.axhline(mean, color=color, ls=":", lw=1)
                if spread > 0:
                    ax.axhspan(mean - spread, mean + spread, color=color, alpha=0.15, lw=0)
        if not folds:
            ax.set_title(f"{split_title(split)} (bars: half-range over seeds)")
        else:
            ax.set_title(split_title(split) + (f"\nmean ± standard deviation over {count} "
                         "folds (disjoint test units)" if count > 1 else ""), fontsize=10)
        ax.set_xlabel(f"{snr_heading(rows)} (dotted: clean)")
        ax.grid(alpha=0.3)
        ax.legend()
    axes[0].set_ylabel("compound-type exact match")
    axes[0].set_ylim(0, 1.02)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", nargs="+", help="results.json of each seed's run")
    parser.add_argument("--out", required=True)
    parser.add_argument("--over", choices=("seeds", "folds"), default="seeds",
                        help="folds: the runs are folds of one split, test units disjoint "
                             "(checked on each run's predictions.npz); the spread is the "
                             "standard deviation (ddof=1), not the half-range")
    args = parser.parse_args(argv)
    try:
        runs = [json.loads(Path(p).read_text()) for p in args.results]
        rows = spread_rows(runs, args.over)
        if args.over == "folds":
            refuse_shared_tests(args.results, runs)
    except (OSError, ValueError, KeyError) as err:
        print(f"seed_spread: error: {err}", file=sys.stderr)
        return 2
    here = commit_state()
    for row in rows:
        row["provenance"] = {**here, **row["provenance"]}
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "results.json").write_text(json.dumps(rows, indent=1) + "\n")
    text = table(rows)
    (out / "results.md").write_text(text + "\n")
    figure(rows, out / "accuracy_vs_snr.png")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
