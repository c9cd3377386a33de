"""How far each fault kind raises a record's IAS fluctuation power over the healthy gearbox's.

Run ``python experiments/fault_power.py --data data/benchmark.h5 [--out FILE.json]``.

Noise at an SNR on each record's own power (:func:`datasets.features.add_noise`)
is as much stronger, at one SNR, as the faults a record holds raise its power. For every
record with one fault, the power of its fluctuation over the healthy gearbox's at its
operating condition (:class:`datasets.noise_floor.NoiseFloor`, simulated from the file's
config) [dB]; printed per kind: the records, the median and the 10th and 90th
percentiles. Reads labels and signals of the whole file: a description of the dataset,
not a design choice.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from experiments.data_file import check_data_file  # noqa: E402
from sim import FAULT_KINDS  # noqa: E402


def power_over_floor(signals, operating, floor) -> np.ndarray:
    """Each record's fluctuation power over the floor's at its condition [dB], (n,)."""
    signals = np.asarray(signals, np.float64)
    return 10.0 * np.log10(signals.var(axis=1) / floor.at(operating))


def by_kind(rise_db, kinds) -> dict:
    """Per fault kind, over the records holding that kind alone: ``records``, ``median``,
    ``p10``, ``p90`` [dB] (None for a kind no record holds alone)."""
    kinds = np.asarray(kinds) > 0
    single = kinds.sum(axis=1) == 1
    out = {}
    for k, kind in enumerate(FAULT_KINDS):
        values = rise_db[single & kinds[:, k]]
        out[kind] = {"records": int(values.size),
                     **{name: (float(np.percentile(values, q)) if values.size else None)
                        for name, q in (("median", 50), ("p10", 10), ("p90", 90))}}
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", required=True, help="a dataset HDF5 file")
    parser.add_argument("--out", type=Path, help="a JSON file for the figures")
    args = parser.parse_args(argv)
    check_data_file(parser, args.data)

    from datasets.noise_floor import NoiseFloor
    from datasets.store import load_arrays

    floor = NoiseFloor.of_file(args.data)
    data = load_arrays(args.data)
    result = by_kind(power_over_floor(data["signals"], data["operating"], floor), data["kinds"])
    print("fluctuation power of one-fault records over the healthy gearbox's [dB]")
    for kind, row in result.items():
        if row["records"]:
            print(f"  {kind:18s} {row['records']:5d} records: median {row['median']:5.1f}, "
                  f"10-90 % {row['p10']:5.1f} to {row['p90']:5.1f}")
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps({"by_kind": result}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
