"""Does more simulation help the network, and how much? A learning curve (issue 39).

Run ``python benchmarks/learning_curve.py --out DIR [--records 1000 2000 4000 7000]
[--units 10 20] [OVERRIDE ...]``.

Trains ``train.py``'s recipe (the overrides, e.g. ``experiment=benchmark_schema2_1``) on
parts of one split's training records, the validation and test records always the whole
split's: on ``--records`` of them drawn at random, on every record of ``--units`` of its
units, and on all of them (the last point of both curves). A smaller part is a subset of
a larger one (``datasets.splits.subsample_train``: one permutation a seed). Each run's
figure is the validation exact match at its checkpoint (the epoch ``trainer.monitor``
chose, at ``data.eval_snr_db``), with that epoch and the epochs run; no test record is
read for the curve (each run still writes its test metrics, as ``train.py`` does).

A point trained already is read, one stopped midway resumed; ``--all-run RUN`` reads a
finished run of the same overrides on the whole split as the last point.

Writes into ``--out``: one run directory a point (``records_<n>``, ``units_<n>``,
``all``), ``learning_curve.json`` (every point) and ``learning_curve.png`` (exact match
against training records and against training units, log axes in the records). Printed:
the table, and the curve's last slope, the change in exact match per doubling of the
records between its last two points: still rising at the full set, the recipe would gain
from more records.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # run as a script, benchmarks/ is sys.path[0], not the root
    sys.path.insert(0, str(ROOT))


def compose_train(overrides: list[str]):
    """``train.py``'s config with the overrides."""
    from hydra import compose, initialize_config_dir

    with initialize_config_dir(config_dir=str(ROOT / "configs"), version_base="1.3"):
        return compose(config_name="train", overrides=overrides)


def checkpoint_point(run_dir: Path, monitor: str) -> dict:
    """The run's validation exact match at the epoch its ``monitor`` chose, from its
    ``metrics.csv`` (the lowest loss, or the highest of a score)."""
    from models.learned.metrics_file import read_metrics

    rows = [r for r in read_metrics(run_dir / "metrics.csv")
            if math.isfinite(r.get(monitor, math.nan))]
    if not rows:
        raise SystemExit(f"{run_dir}: no epoch with a finite {monitor}")
    pick = (min if monitor.endswith("loss") else max)(rows, key=lambda r: r[monitor])
    return {"val_exact_match": pick["val_exact_match"], "best_epoch": int(pick["epoch"]),
            "epochs_run": len(rows), "monitor": monitor, "monitor_value": pick[monitor]}


def run_point(overrides: list[str], name: str, part: list[str], out: Path,
              run_dir: Path | None = None) -> dict:
    """Train one point of the curve into ``out / name`` (or read ``run_dir``, a run of
    it made already); its figures. A point trained before (its ``test_metrics.json``) is
    read, not trained again; one stopped midway (its ``last.pt``) is resumed."""
    import train as trainer

    cfg = compose_train([*overrides, *part])
    run_dir = out / name if run_dir is None else run_dir
    done = run_dir / "test_metrics.json"
    if done.is_file():
        summary = json.loads(done.read_text())
    else:
        if (run_dir / "checkpoints" / "last.pt").is_file():
            cfg = compose_train([*overrides, *part, f"trainer.resume={run_dir}"])
        summary = trainer.train(cfg, run_dir)
    point = checkpoint_point(run_dir, str(cfg.trainer.monitor))
    return {"name": name, "n_train_records": summary["n_records"]["train"],
            "n_train_units": units_in(run_dir), **point,
            # the run's epochs, a resume's earlier ones included (older runs: this process's)
            "train_seconds": summary.get("epochs_seconds", summary["train_seconds"]),
            "run_dir": str(run_dir)}


def same_split(run_dir: Path, splits: dict) -> None:
    """Refuse a finished run (``--all-run``) whose train, val or test records are not the
    curve's."""
    if not (run_dir / "test_metrics.json").is_file():
        raise ValueError(f"--all-run {run_dir}: no test_metrics.json (accepted a finished "
                         "train.py run)")
    saved = json.loads((run_dir / "splits.json").read_text())
    for name in ("train", "val", "test"):
        if sorted(saved[name]) != sorted(int(i) for i in splits[name]):
            raise ValueError(f"--all-run {run_dir}: its {name} records are not the curve's "
                             "(accepted a run of the same overrides on the whole split)")


def units_in(run_dir: Path) -> int:
    """Distinct units among a run's training records (its ``splits.json``)."""
    from datasets.splits import read_table

    split = json.loads((run_dir / "splits.json").read_text())
    table = read_table(split["paths"])
    return len({int(g) for g in table.unit_group[split["train"]]})


def slope_per_doubling(points: list[dict]) -> float | None:
    """Exact match gained per doubling of the records between the last two points."""
    pts = sorted(points, key=lambda p: p["n_train_records"])
    if len(pts) < 2 or pts[-1]["n_train_records"] == pts[-2]["n_train_records"]:
        return None
    a, b = pts[-2], pts[-1]
    return (b["val_exact_match"] - a["val_exact_match"]) / math.log2(
        b["n_train_records"] / a["n_train_records"])


def figure(result: dict, path: Path) -> None:
    """Exact match against training records, and against training units."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.6), sharey=True)
    for ax, axis, key, label in ((axes[0], "records", "n_train_records", "training records"),
                                 (axes[1], "units", "n_train_units", "training units")):
        pts = sorted(result[axis] + [result["all"]], key=lambda p: p[key])
        ax.plot([p[key] for p in pts], [p["val_exact_match"] for p in pts], "o-")
        ax.set_xscale("log", base=2)
        ax.set_xlabel(label)
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel("validation exact match")
    fig.suptitle("Learning curve (validation records, the checkpoint's epoch)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--records", type=int, nargs="*", default=[1000, 2000, 4000, 7000])
    parser.add_argument("--units", type=int, nargs="*", default=[10, 20])
    parser.add_argument("--all-run", type=Path, default=None,
                        help="a train.py run of the same overrides on the whole split, read "
                             "as the last point instead of training it again (its splits "
                             "must be the curve's)")
    parser.add_argument("overrides", nargs="*", help="train.py overrides (key=value), "
                        "anywhere on the line")
    argv = list(sys.argv[1:] if argv is None else argv)
    # key=value words are train.py's overrides wherever they stand (a list of sizes
    # before them would otherwise take them in)
    overrides = [a for a in argv if "=" in a and not a.startswith("-")]
    args = parser.parse_args([a for a in argv if a not in overrides])
    if args.overrides:  # a positional word that is no key=value
        parser.error(f"overrides: {args.overrides[0]!r} is not key=value")
    args.overrides = overrides
    for name, values in (("--records", args.records), ("--units", args.units)):
        if any(v < 1 for v in values):
            parser.error(f"{name}: accepted integers >= 1")
    import train as trainer
    from datasets.splits import subsample_train

    # Every part is checked against the split before any training.
    cfg = compose_train(args.overrides)
    try:
        data = trainer.build_data(cfg)
        paths, train_ids = data["paths"], data["splits"]["train"]
        for n in args.records:
            subsample_train(paths, train_ids, records=n, seed=int(cfg.data.split.seed))
        for n in args.units:
            subsample_train(paths, train_ids, units=n, seed=int(cfg.data.split.seed))
        if args.all_run is not None:
            same_split(args.all_run, data["splits"])
    except (ValueError, FileNotFoundError) as err:
        print(f"learning_curve: {err}", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    result = {"overrides": args.overrides, "records": [], "units": []}
    for n in args.records:
        result["records"].append(run_point(args.overrides, f"records_{n}",
                                           [f"data.split.train_records={n}"], args.out))
    for n in args.units:
        result["units"].append(run_point(args.overrides, f"units_{n}",
                                         [f"data.split.train_units={n}"], args.out))
    result["all"] = run_point(args.overrides, "all", [], args.out, args.all_run)
    result["slope_per_doubling"] = slope_per_doubling(result["records"] + [result["all"]])
    (args.out / "learning_curve.json").write_text(json.dumps(result, indent=2))
    figure(result, args.out / "learning_curve.png")
    print("\n| part | training records | training units | val exact match | epoch (of) |")
    print("|---|---:|---:|---:|---:|")
    for p in result["records"] + result["units"] + [result["all"]]:
        print(f"| {p['name']} | {p['n_train_records']} | {p['n_train_units']} | "
              f"{p['val_exact_match']:.3f} | {p['best_epoch']} ({p['epochs_run']}) |")
    slope = result["slope_per_doubling"]
    if slope is not None:
        print(f"\nlast slope: {slope:+.3f} exact match per doubling of the training records")
    print(f"outputs in {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
