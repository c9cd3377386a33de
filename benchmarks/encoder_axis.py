"""Which encoder is enough: accuracy against the encoder itself, one factor at a time.

``python benchmarks/encoder_axis.py --data FILE [--folds 5 --fold 0] --methods trees
[--cnn-checkpoint RUN/checkpoints/best.pt] --out DIR``

The schema-2.1 benchmark's encoder axis (docs/benchmark/DEFINITION_2_1.md, "The encoder
axis"). From the file's own encoder (its ``dataset.encoder``, normally
``Encoder.typical()``: 2048 lines, 50 MHz, 5 ns, its line-error grade), one factor at a
time: lines 256, 1024, 2048, 8192; counter clock 10, 50, 100 MHz; timing jitter 5, 50,
500 ns; line errors 0, 1, 10 times the file's rms (``--factors`` and ``--lines``,
``--clock-mhz``, ``--jitter-ns``, ``--line-errors-x`` take fewer; the file's own value
is always in). Each encoder measures the records and their healthy references as the
file's own does (each unit's line errors, drawn for that encoder from the unit's stream,
and mounting angle; each record's jitter seeds: :func:`benchmarks.support.encoder_noise.
file_encoder_with`, :func:`datasets.measurement.measure_file`), without added noise; the
file's own encoder is measured once and shared by every factor's panel (and read from,
or kept in, the ``<data>.measured/`` cache ``diagnosis.py --measured`` uses; the other
encoders are measured in memory: that cache keeps one entry a file). Each method is
fitted on the fold's training records (split by unit, ``datasets.splits.split_records``;
as ``diagnosis.py --baselines-fit-on train --baselines-fit clean`` does, by its
``run_split``) measured through the same encoder and scored on the fold's test records:
exact match and macro-F1 (``models.metrics.evaluate``). A ``--cnn-checkpoint`` is
scored, not refitted, on its run's own split (``splits.json``), reading the measured
records as in ``diagnosis.py`` (``--cnn-hop``, ``--cnn-whole``).

Beside each point, the encoder's own noise: the rms above the cut (4 x the speed loop's
bandwidth, :func:`datasets.noise_floor.noise_cut_hz`) of the measured less the true IAS
of the test records' healthy references, median over them [rad/s], and as an SNR on the
benchmark's noise axis, the true reference's power above the cut over it [dB]
(:func:`benchmarks.support.encoder_noise.encoder_noise`).

Writes ``results.json`` (one row per factor, value and method, each with its
provenance, as ``diagnosis.py`` writes them; rewritten after each encoder), ``results.md``
and ``encoder_axis.png`` (one panel per factor: exact match against the factor's value,
one line per method, the encoder's noise beside each value, the file's encoder marked)
into ``--out``. Bad input (a missing or broken file, an unknown method, a fold out of
range, a file without an encoder or references) gets one line on stderr and exit code 2,
before any work.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from pathlib import Path
from typing import NamedTuple

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.diagnosis import run_split  # noqa: E402
from benchmarks.support.encoder_noise import encoder_noise, file_encoder_with  # noqa: E402
from benchmarks.support.methods import (  # noqa: E402
    add_baseline_arguments,
    baseline_argument_error,
    checkpoint_splits,
    read_orders,
    takes_any_length,
)
from benchmarks.support.provenance import provenance  # noqa: E402
from models.base import THRESHOLD_CRITERIA  # noqa: E402


class Factor(NamedTuple):
    """One factor of the axis: the encoder's field, its values in ``unit`` (the field's
    value times 10 ** ``-exponent``; None: multiples of the file's own value), its axis
    label and scale."""

    field: str
    values: tuple
    unit: str
    exponent: int | None
    label: str
    log: bool


FACTORS = {
    "lines": Factor("lines", (256, 1024, 2048, 8192), "lines", 0,
                    "lines per revolution", True),
    "clock": Factor("clock_hz", (10, 50, 100), "MHz", 6, "counter clock [MHz]", True),
    "jitter": Factor("jitter_rms", (5, 50, 500), "ns", -9, "timing jitter [ns rms]", True),
    "line_errors": Factor("line_error_rms_deg", (0, 1, 10), "x", None,
                          "line errors [x the file's rms]", False),
}
"""The definition's factors and values (docs/benchmark/DEFINITION_2_1.md)."""
VALUE_OPTIONS = {"lines": "lines", "clock": "clock_mhz", "jitter": "jitter_ns",
                 "line_errors": "line_errors_x"}
"""Each factor's option of values (``--lines``, ``--clock-mhz``, ...)."""


class Point(NamedTuple):
    """One point of a factor's panel: its value, the encoder, whether it is the file's."""

    factor: str
    value: float
    encoder: object
    default: bool


def points(encoder, factors, values=None) -> list[Point]:
    """The encoders of the axis, one factor at a time from ``encoder`` (the file's).

    ``values``: factor -> its values (in the factor's unit; default
    :data:`FACTORS`'); the file's own value is added where missing and its point is the
    file's encoder itself, so that it is measured once for every factor.

    Raises
    ------
    sim.ParameterError
        For a value the encoder refuses (``sim.encoder.Encoder``'s checks).
    """
    out = []
    for name in factors:
        factor = FACTORS[name]
        field = getattr(encoder, factor.field)
        own = 1.0 if factor.exponent is None else round(field * 10.0 ** -factor.exponent, 9)
        chosen = list((values or {}).get(name) or factor.values)
        if not any(math.isclose(v, own, rel_tol=1e-9) for v in chosen):
            chosen.append(own)
        whole = int if factor.field == "lines" else float
        for value in sorted(set(chosen)):
            if math.isclose(value, own, rel_tol=1e-9):
                out.append(Point(name, whole(own), encoder, True))
                continue
            if factor.exponent is None:  # multiples of the file's
                setting = value * field
            else:  # "500.0e-9", not 500 * 1e-9: 5e-07 exactly, as a config writes it
                setting = whole(float(f"{float(value)!r}e{factor.exponent}"))
            out.append(Point(name, whole(value),
                             dataclasses.replace(encoder, **{factor.field: setting}), False))
    return out


def value_cell(row) -> str:
    """A row's value as its table cell, ``(default)`` after the file's own."""
    unit = {"lines": "", "x": "x"}.get(row["unit"], f" {row['unit']}")
    return f"{row['value']:g}{unit}" + (" (default)" if row["default"] else "")


def table(rows) -> str:
    """``results.md``: one line per factor, value and method."""
    lines = ["| factor | value | method | exact match | macro-F1 | encoder noise above the "
             "cut [rad/s rms] | encoder SNR [dB] | test records |",
             "|---|---:|---|---:|---:|---:|---:|---:|"]
    for r in rows:
        lines.append(f"| {r['factor']} | {value_cell(r)} | {r['method']} | "
                     f"{r['exact_match']:.3f} | {r['macro_f1']:.3f} | "
                     f"{r['encoder_noise_rms_rad_s']:.3g} | {r['encoder_snr_db']:.1f} | "
                     f"{r['n_test']} |")
    if rows:
        lines += ["", f"The encoder's noise: the measured less the true IAS of the test "
                  f"records' healthy references above {rows[0]['cut_hz']:g} Hz, median over "
                  "them; its SNR on the benchmark's noise axis (the true reference's power "
                  "above the cut over it). No added noise."]
    return "\n".join(lines)


def figure(rows, path: Path) -> None:
    """One panel per factor: exact match against its value, one line per method, the
    encoder's noise [rad/s rms] and SNR [dB] written at each value, the file's own
    encoder dotted."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    factors = list(dict.fromkeys(r["factor"] for r in rows)) or ["-"]
    ncols = min(len(factors), 2)
    nrows = math.ceil(len(factors) / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(6 * ncols, 4 * nrows), squeeze=False,
                             sharey=True)
    for ax in axes.flat[len(factors):]:
        ax.set_visible(False)
    for ax, name in zip(axes.flat, factors, strict=False):
        mine = [r for r in rows if r["factor"] == name]
        for method in dict.fromkeys(r["method"] for r in mine):
            pts = sorted((r["value"], r["exact_match"], r["default"]) for r in mine
                         if r["method"] == method)
            line, = ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=method)
            ax.plot([p[0] for p in pts if p[2]], [p[1] for p in pts if p[2]], "*", ms=14,
                    color=line.get_color())
        for value, r in {r["value"]: r for r in mine}.items():  # one note per value
            ax.annotate(f"{r['encoder_noise_rms_rad_s']:.2g} rad/s\n"
                        f"{r['encoder_snr_db']:.0f} dB", (value, 0.02),
                        xycoords=ax.get_xaxis_transform(), ha="center", va="bottom",
                        fontsize=7, color="0.3")
            if r["default"]:
                ax.axvline(value, color="0.5", ls=":", lw=1)
        if name in FACTORS:
            factor = FACTORS[name]
            if factor.log:
                ax.set_xscale("log", base=2 if factor.field == "lines" else 10)
            else:
                ax.set_xscale("symlog", linthresh=1)
            ax.set_xlabel(f"{factor.label} (dotted, star: the file's encoder; written: "
                          "its noise above the cut)", fontsize=8)
        ax.set_xticks(sorted({r["value"] for r in mine}))
        ax.set_xticklabels([f"{v:g}" for v in sorted({r["value"] for r in mine})])
        ax.set_ylim(0, 1.02)
        ax.margins(x=0.08)
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
    for ax in axes[:, 0]:
        ax.set_ylabel("compound-type exact match")
    fig.suptitle("accuracy against the encoder, one factor at a time, no added noise",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr, exit code 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def main(argv=None) -> int:
    parser = OneLineParser(prog="encoder_axis", description=__doc__.splitlines()[0])
    parser.add_argument("--data", required=True, help="a schema-2 dataset file made with "
                        "dataset.encoder and dataset.reference=true")
    parser.add_argument("--out", default="outputs/encoder_axis")
    parser.add_argument("--methods", nargs="+", choices=("cnn", "coherence", "envelope",
                                                          "trees", "spectrum_trees"),
                        default=["trees"],
                        help="the diagnosers (diagnosis.py's); cnn: the --cnn-checkpoint, "
                             "scored only (added when a checkpoint is given)")
    parser.add_argument("--cnn-checkpoint", default=None,
                        help="a train.py run's best.pt, split by unit: scored on its run's "
                             "test split, which every method then uses")
    parser.add_argument("--cnn-hop", type=int, default=None,
                        help="as diagnosis.py's: the CNN averages every window this many "
                             "samples apart over each record")
    parser.add_argument("--cnn-whole", action="store_true",
                        help="as diagnosis.py's: the CNN reads each whole record at once")
    parser.add_argument("--folds", type=int, default=5,
                        help="the units dealt into this many folds of test units")
    parser.add_argument("--fold", type=int, default=0, help="the fold tested")
    parser.add_argument("--fractions", nargs=3, type=float, default=[0.7, 0.15, 0.15],
                        help="train, val, test: the units outside the test fold split "
                             "between train and val in the first two's shares (train.py's "
                             "data.split.fractions, so that the methods fit on the "
                             "training records a CNN of that fold trained on)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--factors", nargs="+", choices=tuple(FACTORS), default=list(FACTORS))
    parser.add_argument("--lines", nargs="+", type=int, default=None)
    parser.add_argument("--clock-mhz", nargs="+", type=float, default=None)
    parser.add_argument("--jitter-ns", nargs="+", type=float, default=None)
    parser.add_argument("--line-errors-x", nargs="+", type=float, default=None,
                        help="multiples of the file's line-error rms")
    parser.add_argument("--threshold", choices=THRESHOLD_CRITERIA, default="accuracy",
                        help="what each fitted method's per-kind thresholds maximise "
                             "(the schema-2.1 definition's: accuracy)")
    add_baseline_arguments(parser)  # the baselines read as diagnosis.py's options say
    parser.add_argument("--no-cache", action="store_true",
                        help="measure the file's own encoder anew, not from <data>.measured/")
    try:
        args = parser.parse_args(argv)
    except SystemExit as exit_:
        return exit_.code

    def fail(message: str) -> int:
        print(f"encoder_axis: error: {message}", file=sys.stderr)
        return 2

    # What run_split and methods read that this axis fixes: no noise, one clean fit on the
    # training records (the validation records for --trees-tune only).
    args.snr, args.baselines_fit, args.noise_on = [math.inf], "clean", "record"
    args.cnn_tune_snr, args.on_validation, args.window, args.epochs = None, False, None, None
    args.baselines_fit_on, args.baselines_threshold_check = "train", False
    args.cnn_joint = False
    if baseline_argument_error(args):
        return fail(baseline_argument_error(args))
    if "cnn" in args.methods and not args.cnn_checkpoint:
        return fail("--methods cnn: accepted with --cnn-checkpoint (the CNN is scored on "
                    "each encoder, not trained)")
    if args.cnn_checkpoint and "cnn" not in args.methods:
        args.methods.append("cnn")
    if (args.cnn_hop is not None or args.cnn_whole) and not args.cnn_checkpoint:
        return fail("--cnn-hop, --cnn-whole: accepted with --cnn-checkpoint")
    if args.cnn_hop is not None and (args.cnn_hop < 1 or args.cnn_whole):
        return fail(f"--cnn-hop {args.cnn_hop}: accepted an integer >= 1 [samples], without "
                    "--cnn-whole")

    import h5py

    from datasets.file_check import DatasetFileError, check_dataset_file
    from datasets.measurement import FileEncoder, measure_file
    from datasets.noise_floor import NOISE_CUT_FACTOR, noise_cut_hz
    from datasets.splits import refuse_self_referencing_file, split_records
    from datasets.store import load_arrays
    from sim import ParameterError

    path = args.data
    try:  # every check before any work
        check_dataset_file(path)
    except (DatasetFileError, FileNotFoundError) as err:
        return fail(f"--data {err}")
    with h5py.File(path, "r") as f:
        has_references = "references" in f
    if not has_references:
        return fail(f"--data {path}: holds no references (accepted a schema-2 file made with "
                    "dataset.reference=true: the encoder's noise is measured on them)")
    try:
        refuse_self_referencing_file(path)
        own = FileEncoder.of_file(path)
        cut = noise_cut_hz(path, NOISE_CUT_FACTOR)
    except ValueError as err:
        return fail(f"--data {err}")
    try:
        axis = points(own.encoder, args.factors,
                      {name: getattr(args, option) for name, option in VALUE_OPTIONS.items()})
    except ParameterError as err:
        return fail(str(err))
    try:
        split = split_records(path, tuple(args.fractions), seed=args.seed, by="unit",
                              folds=args.folds, fold=args.fold)
    except ValueError as err:
        return fail(f"--folds {args.folds} --fold {args.fold}: {err}")
    checkpoints = [args.cnn_checkpoint] if args.cnn_checkpoint else []
    if checkpoints:
        try:
            run = checkpoint_splits(args.cnn_checkpoint, path, by="unit")
            if args.cnn_whole:
                takes_any_length(args.cnn_checkpoint)
        except ValueError as err:
            return fail(str(err))
        if not np.array_equal(run["test"], split["test"]):
            return fail(f"--cnn-checkpoint {args.cnn_checkpoint}: its run tested other "
                        f"records than --folds {args.folds} --fold {args.fold} (accepted the "
                        "run of that fold)")
        split = run
    data = load_arrays(path, references=True)
    try:
        read_orders(data, path, args)
    except ValueError as err:
        return fail(str(err))
    top = max(float(data["signals"].max()), float(data["references"].max())) / (2 * math.pi)
    try:  # the measurement's own check, on every encoder, before the first is measured
        for point in axis:
            point.encoder.check_rate(top)
    except ParameterError as err:
        return fail(f"--{VALUE_OPTIONS[point.factor].replace('_', '-')} {point.value:g}: {err}")

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    train, test = split["train"], split["test"]
    whose = ", the CNN's run's split" if checkpoints else ""
    print(f"{len(data['index'])} records: {len(train)} train, {len(test)} test (fold "
          f"{args.fold} of {args.folds} by unit{whose}); {len(axis)} points, "
          f"{len({p.encoder for p in axis})} encoders; the encoder's noise above {cut:g} Hz",
          flush=True)
    source = provenance(checkpoints)
    true = {k: data[k] for k in ("signals", "references")}
    done = {}  # encoder -> (its rows of run_split, noise rms, SNR, the point measured)
    rows = []
    for k, point in enumerate(axis, 1):
        if point.encoder not in done:
            start = time.perf_counter()
            measured = dict(data)  # measure_file replaces its signals and references
            chain = own if point.default else file_encoder_with(own, point.encoder)
            where = measure_file(measured, path, encoder=chain,
                                 cache=point.default and not args.no_cache)
            rms, snr = encoder_noise(true["references"][test], measured["references"][test],
                                     true["references"][test], data["fs"], cut)
            noise = (float(np.median(rms)), float(np.median(snr)))
            print(f"[{k}/{len(axis)}] {point.factor} {point.value:g}: {where} in "
                  f"{time.perf_counter() - start:.1f} s; the encoder's noise {noise[0]:.3g} "
                  f"rad/s ({noise[1]:.1f} dB)", flush=True)
            label = f"{point.factor}={point.value:g}"
            # the validation records only where the trees are tuned on them
            val = split["val"] if args.trees_tune is not None else None
            done[point.encoder] = (run_split(measured, train, test, args, args.snr, label,
                                             checkpoints, val), *noise, k)
            del measured
        else:
            print(f"[{k}/{len(axis)}] {point.factor} {point.value:g}: the encoder of point "
                  f"{done[point.encoder][3]}, scored there", flush=True)
        scored, rms, snr, _ = done[point.encoder]
        for r in scored:
            rows.append({"factor": point.factor, "value": point.value,
                         "unit": FACTORS[point.factor].unit, "default": point.default,
                         "encoder": dataclasses.asdict(point.encoder), "method": r["method"],
                         "exact_match": r["exact_match"], "macro_f1": r["macro_f1"],
                         "encoder_noise_rms_rad_s": rms, "encoder_snr_db": snr,
                         "cut_hz": cut, "n_test": r["n_test"], "threshold": r["threshold"],
                         "split": {"by": "unit", "folds": args.folds, "fold": args.fold,
                                   "of_cnn_run": bool(checkpoints)},
                         "provenance": source if r["method"] == "cnn"
                         else {**source, "checkpoints": {}}})
        (out / "results.json").write_text(json.dumps(rows, indent=1, default=str))
    text = table(rows)
    (out / "results.md").write_text(text + "\n")
    figure(rows, out / "encoder_axis.png")
    print("\n" + text)
    print(f"\ntable: {out / 'results.md'}, {out / 'results.json'}; figure: "
          f"{out / 'encoder_axis.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
