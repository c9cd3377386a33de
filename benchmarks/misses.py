"""What a trained CNN gets wrong, by fault kind: wavinesses missed by order, spalls by size.

Run ``python benchmarks/misses.py --data data/benchmark.h5 --checkpoint
outputs/benchmark/train/checkpoints/best.pt [--split val] [--snr inf 0]``.

Scores the checkpoint's network on its ``train.py`` run's validation split
(default; ``--split test`` for the test split, once the network is chosen)
as ``benchmarks/diagnosis.py --cnn-whole`` reads it (each whole record at
once, the checkpoint's thresholds), clean and at each ``--snr``, with the
noise ``diagnosis.py`` adds (``--noise-on healthy``: on the healthy gearbox's
fluctuation power, as ``diagnosis.py``'s option). Printed per SNR: the exact match, the records
wrong only through the race wavinesses, and per kind the faults missed and
the false alarms, each counted by the other kinds in the records they fell
in; for each distributed kind, the share missed by waviness order and the
median amplitude [um] of the missed and of the found ones; for each localized
kind, the median width, depth and contribution of the missed and of the
found spalls. ``--out`` also writes the figures as JSON.

``--predictions RUN/predictions.npz`` reads the decisions a ``benchmarks/diagnosis.py``
run made instead (its ``--method``, each SNR it scored, on the records it scored:
validation with ``--on-validation``), so that any run of any definition is read
as it was scored, without scoring it again; ``--checkpoint`` is not needed then.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import h5py
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import sim  # noqa: E402
from benchmarks.diagnosis import checkpoint_splits, noisy  # noqa: E402
from datasets.noise_floor import NOISE_ON, NoiseFloor  # noqa: E402
from sim import FAULT_KINDS  # noqa: E402

DISTRIBUTED = [k for k, kind in enumerate(FAULT_KINDS) if kind.startswith("distributed")]
RACES = [k for k in DISTRIBUTED if FAULT_KINDS[k] != "distributed_ball"]


LABELS = ("order", "amplitude", "width", "depth", "contributions")


#: The bins of a waviness's strongest line [Hz] (``by_line_hz``): the speed loop's and the
#: load's wander fills the IAS below about 20 Hz (4 x the loop's bandwidth, the noise
#: axis's cut), where a line is hidden under it.
LINE_BINS_HZ = (0.0, 10.0, 15.0, 20.0, 25.0, 30.0, 40.0, math.inf)


def strongest_line_hz(case, kind: str, order: int, input_rpm: float) -> float:
    """The frequency [Hz] in the carrier frame of the line a waviness of ``order`` lobes
    excites most on ``case``'s bearing at ``input_rpm``, by docs/MODEL.md's "Where a
    waviness shows": the ball pass ``l BPFI`` for an inner race, ``|l BPFI - N f_p|`` for
    an outer race (``f_p`` the planet's rotation seen from the carrier), with ``l`` the
    one that makes the load zone's harmonic ``|l Z - N|`` smallest; ``N f_b`` (the ball's
    spin) for a ball.
    """
    import sim

    freqs = sim.characteristic_frequencies(case.gearbox, case.bearing,
                                           sim.Operating(input_speed_rpm=float(input_rpm)))
    part = kind.split("_", 1)[1]
    if part == "ball":
        return order * freqs.ball_spin
    balls = case.bearing.n_balls
    first = 0 if part == "outer" else 1
    ball_pass = min(range(first, first + 4), key=lambda n: (abs(n * balls - order), n))
    if part == "inner":
        return ball_pass * freqs.bpfi
    return abs(ball_pass * freqs.bpfi - order * freqs.planet_relative)


def misses(truth, predicted, labels, line_hz=None) -> dict:
    """Errors of predicted kinds against the truth, (n, 6) bool each.

    ``labels`` maps each name of :data:`LABELS` to the records' (n, 6) array
    of that label (``datasets``' schema: NaN where a kind is absent or does
    not have it): the waviness ``order`` and ``amplitude`` [m] of the
    distributed faults, the spalls' ``width`` and ``depth`` [m], and every
    fault's ``contributions``; ``line_hz`` (n, 6), optional, the frequency [Hz] of each
    waviness's strongest line (:func:`strongest_line_hz`), NaN elsewhere. Returns the
    exact match, ``race_only`` (records
    wrong through race wavinesses alone) and, per kind, ``faults``,
    ``missed``, ``missed_beside`` ({other kind: [missed, faults]} over the
    records that also hold that kind), ``false_alarms`` and
    ``false_alarms_beside`` (how many of them fell in records holding each
    other kind); for
    distributed kinds also ``by_order`` ({order: [missed, faults]}) and the
    median amplitude [m] of the missed (``missed_amplitude``) and found ones;
    for localized kinds the medians of the missed and found spalls' width
    and depth [m], and for every kind of their contribution.
    """
    truth, predicted = np.asarray(truth, bool), np.asarray(predicted, bool)
    labels = {name: np.asarray(labels[name], float) for name in LABELS}
    wrong = truth != predicted
    others = [k for k in range(len(FAULT_KINDS)) if k not in RACES]
    out = {"records": int(len(truth)), "exact_match": float(1.0 - wrong.any(1).mean()),
           "race_only": int((wrong[:, RACES].any(1) & ~wrong[:, others].any(1)).sum()),
           "per_kind": {}}
    for k, kind in enumerate(FAULT_KINDS):
        missed, found = truth[:, k] & ~predicted[:, k], truth[:, k] & predicted[:, k]
        false_alarm = ~truth[:, k] & predicted[:, k]
        besides = [(j, other) for j, other in enumerate(FAULT_KINDS) if j != k]
        row = {"faults": int(truth[:, k].sum()), "missed": int(missed.sum()),
               "false_alarms": int(false_alarm.sum()),
               "missed_beside": {other: [int((missed & truth[:, j]).sum()),
                                         int((truth[:, k] & truth[:, j]).sum())]
                                 for j, other in besides},
               "false_alarms_beside": {other: int((false_alarm & truth[:, j]).sum())
                                       for j, other in besides}}
        names = ("amplitude",) if k in DISTRIBUTED else ("width", "depth")
        for name in (*names, "contributions"):
            row[f"missed_{name}"] = _median(labels[name][missed, k])
            row[f"found_{name}"] = _median(labels[name][found, k])
        if k in DISTRIBUTED:
            orders = labels["order"][:, k]
            row["by_order"] = {int(o): [int((missed & (orders == o)).sum()),
                                        int((truth[:, k] & (orders == o)).sum())]
                               for o in np.unique(orders[truth[:, k] & np.isfinite(orders)])}
        if k in DISTRIBUTED and line_hz is not None:
            hz = np.asarray(line_hz, float)[:, k]
            row["by_line_hz"] = {
                f"{lo:g}-{hi:g}": [int((missed & (hz >= lo) & (hz < hi)).sum()),
                                   int((truth[:, k] & (hz >= lo) & (hz < hi)).sum())]
                for lo, hi in zip(LINE_BINS_HZ[:-1], LINE_BINS_HZ[1:], strict=True)}
        out["per_kind"][kind] = row
    return out


def _median(values) -> float | None:
    """The median of the finite values, None if there are none (labels unknown)."""
    values = np.asarray(values, float)
    values = values[np.isfinite(values)]
    return float(np.median(values)) if values.size else None


def _um(metres: float | None) -> str:
    return "-" if metres is None else f"{metres * 1e6:.2f} um"


def _spall(row: dict, which: str) -> str:
    """A spall group's median width, depth and contribution, as text."""
    width, depth = row[f"{which}_width"], row[f"{which}_depth"]
    share = row[f"{which}_contributions"]
    if width is None:
        return "-"
    return (f"{width * 1e3:.2f} mm x {depth * 1e6:.1f} um, contribution "
            + ("-" if share is None else f"{share:.2f}"))


def report(result: dict, snr_db: float) -> str:
    """One SNR's figures as text."""
    snr = "clean" if math.isinf(snr_db) else f"{snr_db:g} dB"
    lines = [f"{snr}: exact match {result['exact_match']:.3f} over {result['records']} records; "
             f"{result['race_only']} wrong through the race wavinesses alone"]
    for kind, row in result["per_kind"].items():
        line = (f"  {kind:18s} missed {row['missed']:4d} of {row['faults']:4d}, "
                f"false alarms {row['false_alarms']:4d}")
        if "by_order" in row and row["missed"]:
            line += ("; missed by order " + " ".join(f"{o}:{m}/{n}" for o, (m, n)
                                                     in row["by_order"].items())
                     + "; amplitude missed " + _um(row["missed_amplitude"]) + ", found "
                     + _um(row["found_amplitude"]))
            if "by_line_hz" in row:
                line += ("; missed by its strongest line [Hz] " + " ".join(
                    f"{b}:{m}/{n}" for b, (m, n) in row["by_line_hz"].items() if n))
        elif "missed_width" in row and row["missed"]:
            line += ("; missed " + _spall(row, "missed") + ", found " + _spall(row, "found"))
        beside = {other: f"{m}/{n}" for other, (m, n) in row["missed_beside"].items() if m}
        if beside:
            line += ("; missed beside " + ", ".join(f"{other} {n}" for other, n
                                                    in beside.items()))
        beside = {other: n for other, n in row["false_alarms_beside"].items() if n}
        if beside:
            line += ("; false alarms beside " + ", ".join(f"{other} {n}" for other, n
                                                          in beside.items()))
        lines.append(line)
    return "\n".join(lines)


def checkpoint_parser(description: str, checkpoint_help: str = "a train.py run's best.pt"
                      ) -> argparse.ArgumentParser:
    """The arguments of a script that scores a checkpoint on its run's split at SNRs."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--data", required=True, help="the dataset the checkpoint's run read")
    parser.add_argument("--checkpoint", required=True, help=checkpoint_help)
    parser.add_argument("--split", choices=("val", "test"), default="val")
    parser.add_argument("--snr", type=float, nargs="+", default=[math.inf, 0.0])
    parser.add_argument("--seed", type=int, default=0, help="noise seed, as diagnosis.py's")
    parser.add_argument("--out", type=Path, help="a JSON file for the figures")
    return parser


def parse_checkpoint_arguments(parser: argparse.ArgumentParser, argv=None):
    """``parser``'s arguments, the files checked before any work."""
    args = parser.parse_args(argv)
    for name in ("data", "checkpoint"):
        if not Path(getattr(args, name)).is_file():
            parser.error(f"--{name} {getattr(args, name)}: no such file")
    from datasets.file_check import DatasetFileError, check_dataset_file

    try:  # whole and finite, before the network is loaded
        check_dataset_file(args.data)
    except DatasetFileError as err:
        parser.error(f"--data {err}")
    return args


def split_reader(args):
    """The checkpoint's diagnoser, reading whole records as diagnosis.py --cnn-whole does,
    its run's ``--split`` rows and those records' arrays."""
    from datasets.store import load_arrays
    from models.learned.cnn_diagnoser import CNNDiagnoser

    cnn = CNNDiagnoser.from_checkpoint(args.checkpoint)
    if cnn.model_.fixed_length is None:
        cnn.length, cnn.window, cnn.whole = None, None, True
    rows = checkpoint_splits(args.checkpoint, args.data)[args.split]
    return cnn, rows, load_arrays(args.data, rows)


def snr_key(snr_db: float) -> str:
    """How the JSON names an SNR: ``inf`` or the number."""
    return "inf" if math.isinf(snr_db) else f"{snr_db:g}"


def write_json(path: Path | None, payload: dict) -> None:
    """Write the figures to ``--out``, if given."""
    if path:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(payload, indent=1))


def from_predictions(path: Path, data: str, method: str) -> dict:
    """Each SNR's :func:`misses` of ``method``'s decisions in a ``diagnosis.py`` run's
    ``predictions.npz`` (its split by unit, else its first), keyed by :func:`snr_key`.

    Raises
    ------
    ValueError
        A method the file does not hold, or records whose truth is not the file's.
    """
    with np.load(path) as saved:
        held = dict(saved)
    split = "unit" if "unit/record" in held else next(k for k in held if k.endswith(
        "/record")).split("/")[0]
    rows = held[f"{split}/record"].astype(np.int64)
    order = np.argsort(rows)  # h5py reads rows in increasing order
    with h5py.File(data, "r") as f:
        labels = {name: f[f"labels/{name}"][np.sort(rows)] for name in LABELS}
        truth = f["labels/kinds"][np.sort(rows)].astype(bool)
        rpm = f["operating/input_speed_rpm"][np.sort(rows)]
        case = sim.Case.from_dict({**json.loads(f["records/case"][0]), "faults": []})
    line_hz = np.full(truth.shape, np.nan)
    for k in DISTRIBUTED:
        for i in np.flatnonzero(truth[:, k] & np.isfinite(labels["order"][:, k])):
            line_hz[i, k] = strongest_line_hz(case, FAULT_KINDS[k],
                                              int(labels["order"][i, k]), rpm[i])
    if not np.array_equal(truth, held[f"{split}/truth"][order]):
        raise ValueError(f"{path}: its records' truth is not {data}'s (accepted the "
                         "predictions of a run on that file)")
    prefix = f"{split}/{method}/"
    snrs = [k[len(prefix):-len("/kinds")] for k in held
            if k.startswith(prefix) and k.endswith("/kinds")]
    if not snrs:
        methods = sorted({k.split("/")[1] for k in held if k.count("/") == 3})
        raise ValueError(f"--method {method}: {path} holds {methods}")
    return {snr_key(float(s)): misses(truth, held[f"{prefix}{s}/kinds"][order], labels,
                                      line_hz) for s in snrs}


def main(argv=None) -> int:
    parser = checkpoint_parser(__doc__.splitlines()[0])
    parser.add_argument("--noise-on", choices=NOISE_ON, default="record",
                        help="what each SNR is set on, as diagnosis.py's --noise-on")
    parser.add_argument("--predictions", type=Path, default=None,
                        help="a diagnosis.py run's predictions.npz: its decisions read, "
                             "nothing scored (then no --checkpoint)")
    parser.add_argument("--method", default="cnn", help="with --predictions: whose")
    if argv is None:
        argv = sys.argv[1:]
    if "--predictions" in argv:
        args = parser.parse_args([*argv, "--checkpoint", "-"]
                                 if "--checkpoint" not in argv else argv)
        for name in ("data", "predictions"):
            if not Path(getattr(args, name)).is_file():
                parser.error(f"--{name} {getattr(args, name)}: no such file")
        try:
            results = from_predictions(args.predictions, args.data, args.method)
        except (ValueError, KeyError) as err:
            parser.error(str(err))
        for key, result in results.items():
            print(report(result, float(key)), flush=True)
        write_json(args.out, {"predictions": str(args.predictions), "method": args.method,
                              "by_snr_db": results})
        return 0
    args = parse_checkpoint_arguments(parser, argv)

    from models.base import Records

    cnn, rows, data = split_reader(args)
    powers = (NoiseFloor.of_file(args.data).at(data["operating"])
              if args.noise_on == "healthy" else None)
    with h5py.File(args.data, "r") as f:
        labels = {name: f[f"labels/{name}"][:][rows] for name in LABELS}
    results = {}
    for snr in args.snr:
        records = noisy(Records.from_arrays(data), snr, args.seed + 1, rows, powers)
        result = misses(data["kinds"], cnn.predict(records).kinds, labels)
        results[snr_key(snr)] = result
        print(report(result, snr), flush=True)
    write_json(args.out, {"split": args.split, "noise_on": args.noise_on, "by_snr_db": results})
    return 0


if __name__ == "__main__":
    sys.exit(main())
