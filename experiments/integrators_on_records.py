"""Do two generations of the same records by two integrators agree (issue 42, issue 38)?

Reads two generator work directories (``<output>.parts``: one ``.npz`` per record) made
from the same config but for ``signal.integrator``, and compares every record both
hold, on what a classifier reads and on the labels:

- the vibratory RMS of the stored IAS above the noise cut (20 Hz: the speed loop's
  wander below it is the same on both), relative difference;
- the level of the reference's ``--lines`` strongest Welch peaks above the cut [dB],
  all of them and those within 40 dB of the record's strongest;
- the energy-share label of each fault (``label_contributions``), largest difference;
- the healthy reference's RMS, as the record's.

Printed: the median and the largest of each over the records, and the record it falls
on; and the strong lines' differences by the record's load. Used once, on the first 227
records of ``dataset=benchmark_schema2_1`` made by RK4 before the benchmark's definition
moved to the IMEX step, against the IMEX ones: equal but at 100 N m, where a record
whose meshes separate is not converged in the step for either integrator (RK4 against
its own half step: 0.56-0.88 dB on three of them, docs/MODEL.md).

``python experiments/integrators_on_records.py RK4_PARTS IMEX_PARTS [--lines 12]``
"""

from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path

import numpy as np
import scipy.signal

FS = 5120.0
CUT_HZ = 20.0
STRONG_DB = 40.0
"""A line within this of the record's strongest counts as strong."""


def above_cut(x: np.ndarray) -> np.ndarray:
    """``x`` high-passed at :data:`CUT_HZ` (4th-order Butterworth, both ways)."""
    sos = scipy.signal.butter(4, CUT_HZ, "highpass", fs=FS, output="sos")
    return scipy.signal.sosfiltfilt(sos, np.asarray(x, float))


def compare(a: np.ndarray, b: np.ndarray, lines: int) -> tuple[float, float, float]:
    """Relative RMS difference above the cut, the largest line difference [dB], and the
    largest over the lines within :data:`STRONG_DB` of the record's strongest."""
    x, y = above_cut(a), above_cut(b)
    f, p = scipy.signal.welch(x, FS, nperseg=2048)
    _, q = scipy.signal.welch(y, FS, nperseg=2048)
    keep = f > CUT_HZ
    peaks, _ = scipy.signal.find_peaks(10 * np.log10(p[keep]), prominence=6.0)
    best = np.flatnonzero(keep)[peaks[np.argsort(-p[keep][peaks])[:lines]]]
    db = np.abs(10 * np.log10(q[best] / p[best]))
    strong = 10 * np.log10(p[best] / p[best].max()) >= -STRONG_DB
    return float(np.std(y) / np.std(x) - 1), float(db.max()), float(db[strong].max())


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("first", type=Path)
    parser.add_argument("second", type=Path)
    parser.add_argument("--lines", type=int, default=12)
    args = parser.parse_args(argv)
    for d in (args.first, args.second):
        if not d.is_dir():
            parser.error(f"{d}: not a directory of records (a generator's .parts)")
    names = sorted({p.name for p in args.first.glob("*.npz")}
                   & {p.name for p in args.second.glob("*.npz")})
    if not names:
        parser.error("the two directories share no record")
    by_load = defaultdict(list)  # load [N m] -> the strong lines' differences
    rows = {"signal RMS [%]": [], "lines [dB]": [], "lines within 40 dB of the strongest [dB]": [],
            "reference RMS [%]": [], "energy share": []}
    for name in names:
        with np.load(args.first / name) as a, np.load(args.second / name) as b:
            rms, db, strong_db = compare(a["signal"], b["signal"], args.lines)
            ref_rms = compare(a["reference"], b["reference"], args.lines)[0]
            share = float(np.abs(a["label_contributions"].astype(float)
                                 - b["label_contributions"].astype(float)).max())
            load = json.loads(str(a["meta"]))["operating"][1]
        rows["signal RMS [%]"].append(100 * abs(rms))
        rows["lines [dB]"].append(db)
        rows["lines within 40 dB of the strongest [dB]"].append(strong_db)
        rows["reference RMS [%]"].append(100 * abs(ref_rms))
        rows["energy share"].append(share)
        by_load[load].append(strong_db)
    print(f"\n{len(names)} records in both\n")
    print("| measure | median | largest | at record |\n|---|---:|---:|---|")
    for measure, values in rows.items():
        v = np.array(values)
        k = int(np.argmax(v))
        print(f"| {measure} | {np.median(v):.4f} | {v[k]:.4f} | {names[k][:-4]} |")
    print(f"\nThe lines within {STRONG_DB:g} dB of the strongest, by load\n")
    print("| load [N m] | records | over 0.2 dB | median [dB] | largest [dB] |\n"
          "|---:|---:|---:|---:|---:|")
    for load in sorted(by_load):
        v = np.array(by_load[load])
        print(f"| {load:g} | {v.size} | {int((v > 0.2).sum())} | {np.median(v):.3f} | "
              f"{v.max():.3f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
