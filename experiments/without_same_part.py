"""The records of a data file that hold no waviness and spall of the same part, as a data file.

Run ``python experiments/without_same_part.py --data data/benchmark.h5 --out
data/benchmark_without_same_part.h5``.

For a network trained and tested on the population that
``'+dataset.faults.exclude=[[distributed_inner,localized_inner],[distributed_outer,
localized_outer],[distributed_ball,localized_ball]]'`` generates, without
simulating it: every record that holds none of those pairs
(:func:`models.metrics.same_part_compound`), with all its labels and the file's
attributes. The stored config gains that ``exclude`` and ``n_records`` becomes
the new count. Dropping records is not drawing them again: within each number
of faults the classes are those a generated file would hold, but pairs and
triples are rarer (a generated file keeps the weights of the number of faults).
Refuses an existing ``--out``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import h5py
import numpy as np
from omegaconf import OmegaConf

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from experiments.data_file import check_data_file  # noqa: E402
from experiments.kind_subset import write_subset  # noqa: E402
from models.metrics import SAME_PART_PAIRS, same_part_compound  # noqa: E402


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, required=True, help="a dataset file")
    parser.add_argument("--out", type=Path, required=True, help="the new data file")
    args = parser.parse_args(argv)
    if args.out.exists():
        parser.error(f"--out {args.out}: exists; accepted a new file (nothing is overwritten)")
    check_data_file(parser, args.data)
    with h5py.File(args.data, "r") as f:
        rows = np.flatnonzero(~same_part_compound(f["labels/kinds"][:]))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    write_subset(args.data, args.out, rows)
    with h5py.File(args.out, "r+") as g:
        config = OmegaConf.create(g.attrs["config"])
        config.dataset.faults.exclude = [list(pair) for pair in SAME_PART_PAIRS]
        config.dataset.n_records = len(rows)
        g.attrs["config"] = OmegaConf.to_yaml(config)
        g.attrs["subset_of"] = str(args.data)
    print(f"{args.out}: {len(rows)} of the records of {args.data}, none holding a waviness "
          "and a spall of the same part")
    return 0


if __name__ == "__main__":
    sys.exit(main())
