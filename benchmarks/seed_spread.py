"""The benchmark's rows over several seeds: each figure as its mean and its spread.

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


def spread_rows(runs) -> list[dict]:
    """Rows joined over ``runs`` (lists of ``diagnosis.py`` rows, one per seed).

    Raises
    ------
    ValueError
        Fewer than two runs, a run sharing no row with the first, or runs of
        different noise.
    """
    if len(runs) < 2:
        raise ValueError(f"{len(runs)} run(s): accepted two or more, one per seed")
    keyed = [{(r["split"], r["method"], r["snr_db"]): r for r in rows} for rows in runs]
    noise = {r.get("noise_on") for rows in runs for r in rows}
    if len(noise) > 1:
        raise ValueError(f"the runs set the noise on {sorted(map(str, noise))}: accepted "
                         "runs of one noise definition")
    for k, run in enumerate(keyed[1:], start=1):
        if not set(run) & set(keyed[0]):
            raise ValueError(f"run {k} shares no row (split, method, SNR) with run 0: "
                             "accepted runs of the same benchmark, one per seed")
    keys = list(dict.fromkeys(key for run in keyed for key in run))
    out = []
    for key in keys:
        holding = [run[key] for run in keyed if key in run]
        values = [figures_of(r) for r in holding]
        row = {"split": key[0], "method": key[1], "snr_db": key[2],
               "noise_on": runs[0][0].get("noise_on"), "seeds": len(holding),
               "n_test": [r["n_test"] for r in holding],
               "provenance": {"seeds": [r.get("provenance") for r in holding]}}
        for name in FIGURES:
            v = np.array([f[name] for f in values], float)
            finite = v[np.isfinite(v)]
            row[name] = {"mean": float(finite.mean()) if finite.size else math.nan,
                         "spread": float(np.ptp(finite) / 2) if finite.size else math.nan,
                         "values": v.tolist()}
        out.append(row)
    return out


def cell(figure: dict, digits: int = 3) -> str:
    """``mean ± spread`` of one figure (the value alone from one seed), ``-`` where it has
    none."""
    if math.isnan(figure["mean"]):
        return "-"
    if len(figure["values"]) == 1:
        return f"{figure['mean']:.{digits}f}"
    return f"{figure['mean']:.{digits}f} ± {figure['spread']:.{digits}f}"


def table(rows) -> str:
    seeds = max((r["seeds"] for r in rows), default=0)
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
    lines += ["", f"Mean ± half-range over {seeds} seeds (each its own split and "
              "initialisation); a figure without a range is one seed's."]
    return "\n".join(lines)


def figure(rows, path: Path) -> None:
    """Exact match against SNR, one panel per split, a bar over the seeds at each point."""
    import matplotlib.pyplot as plt

    splits = list(dict.fromkeys(r["split"] for r in rows))
    fig, axes = split_panels(splits)
    for ax, split in zip(axes, splits, strict=True):
        for name in dict.fromkeys(r["method"] for r in rows if r["split"] == split):
            mine = [r for r in rows if r["method"] == name and r["split"] == split]
            finite = sorted(((r["snr_db"], r["exact_match"]) for r in mine
                             if not math.isinf(r["snr_db"])), key=lambda p: p[0])
            clean = [r["exact_match"] for r in mine if math.isinf(r["snr_db"])]
            seeds = max(r["seeds"] for r in mine)
            bars = ax.errorbar([s for s, _ in finite], [f["mean"] for _, f in finite],
                               yerr=[f["spread"] for _, f in finite], fmt="o-", capsize=3,
                               label=f"{name}, {seeds} seeds" if seeds > 1 else name)
            if clean:
                color = bars.lines[0].get_color()
                mean, spread = clean[0]["mean"], clean[0]["spread"]
                ax.axhline(mean, color=color, ls=":", lw=1)
                if spread > 0:
                    ax.axhspan(mean - spread, mean + spread, color=color, alpha=0.15, lw=0)
        ax.set_title(f"{split_title(split)} (bars: half-range over seeds)")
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
    args = parser.parse_args(argv)
    try:
        rows = spread_rows([json.loads(Path(p).read_text()) for p in args.results])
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
