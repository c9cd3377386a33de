"""The records of a run's training and validation splits that hold one fault kind, as a data file.

Run ``python experiments/kind_subset.py --data data/benchmark_long_10k.h5 --run
outputs/benchmark/train10k_long_reference --kind localized_inner --out
data/probe_inner_spall_long.h5``.

For a probe that trains a network on one population only (``train.py
data.paths=[OUT]``): every record of ``--run``'s ``splits.json`` training and
validation splits that holds ``--kind``, with all its labels and the file's
attributes (its config, so a healthy reference can still be simulated);
``n_records`` is the new count. The run's test split stays out, so a network
trained on the new file has seen none of it. Refuses an existing ``--out``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import h5py
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from experiments.data_file import check_data_file  # noqa: E402
from sim import FAULT_KINDS  # noqa: E402


def kind_rows(kinds, splits: dict, kind: str) -> np.ndarray:
    """Sorted rows of the ``train`` and ``val`` splits whose ``kinds`` (n, 6) hold ``kind``."""
    rows = np.sort(np.concatenate([np.asarray(splits["train"], np.int64),
                                   np.asarray(splits["val"], np.int64)]))
    return rows[np.asarray(kinds)[rows, FAULT_KINDS.index(kind)] > 0]


def write_subset(source: Path, out: Path, rows) -> None:
    """Copy ``rows`` of every per-record dataset of ``source`` (the rest whole) to ``out``."""
    with h5py.File(source, "r") as f, h5py.File(out, "x") as g:
        n = int(f.attrs["n_records"])
        g.attrs.update(dict(f.attrs))
        g.attrs["n_records"] = len(rows)

        def copy(name, obj):
            if isinstance(obj, h5py.Group):
                g.require_group(name)
                return
            data = obj[:]
            if obj.shape and obj.shape[0] == n:
                data = data[rows]
            g.create_dataset(name, data=data, dtype=obj.dtype)
            g[name].attrs.update(dict(obj.attrs))

        f.visititems(copy)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, required=True, help="the run's data file")
    parser.add_argument("--run", type=Path, required=True, help="a train.py run directory")
    parser.add_argument("--kind", required=True, choices=FAULT_KINDS)
    parser.add_argument("--out", type=Path, required=True, help="the new data file")
    args = parser.parse_args(argv)
    check_data_file(parser, args.data)
    if not (args.run / "splits.json").is_file():
        parser.error(f"--run {args.run}: no splits.json in it (a train.py run directory)")
    if args.out.exists():
        parser.error(f"--out {args.out}: exists; accepted a new file (nothing is overwritten)")
    splits = json.loads((args.run / "splits.json").read_text())
    if [Path(p).resolve() for p in splits["paths"]] != [args.data.resolve()]:
        parser.error(f"--run {args.run} was trained on {splits['paths']}, not on --data "
                     f"{args.data}")
    with h5py.File(args.data, "r") as f:
        rows = kind_rows(f["labels/kinds"][:], splits, args.kind)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    write_subset(args.data, args.out, rows)
    print(f"{args.out}: {len(rows)} records of {args.run}'s training and validation splits "
          f"holding {args.kind}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
