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

from benchmarks.diagnosis import checkpoint_splits, noisy  # noqa: E402
from datasets.noise_floor import NOISE_ON, NoiseFloor  # noqa: E402
from sim import FAULT_KINDS  # noqa: E402

DISTRIBUTED = [k for k, kind in enumerate(FAULT_KINDS) if kind.startswith("distributed")]
RACES = [k for k in DISTRIBUTED if FAULT_KINDS[k] != "distributed_ball"]


LABELS = ("order", "amplitude", "width", "depth", "contributions")


def misses(truth, predicted, labels) -> dict:
    """Errors of predicted kinds against the truth, (n, 6) bool each.

    ``labels`` maps each name of :data:`LABELS` to the records' (n, 6) array
    of that label (``datasets``' schema: NaN where a kind is absent or does
    not have it): the waviness ``order`` and ``amplitude`` [m] of the
    distributed faults, the spalls' ``width`` and ``depth`` [m], and every
    fault's ``contributions``. Returns the exact match, ``race_only`` (records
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


def main(argv=None) -> int:
    parser = checkpoint_parser(__doc__.splitlines()[0])
    parser.add_argument("--noise-on", choices=NOISE_ON, default="record",
                        help="what each SNR is set on, as diagnosis.py's --noise-on")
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
