"""What a store of per-record readings saves a benchmark's second split: the baselines'
readings of the same records computed, stored, and read back, side by side.

``python benchmarks/readings_store_speed.py [--records 100] [--repeats 3]``

Records of the schema-2.1 benchmark's length (3.2 s at the default sampling rate, one
operating condition, each with a reference), read by the three baselines whose
per-record readings :class:`models.classical.row_store.RowStore` keeps: the trees at the
benchmark's settings, the spectrum trees and the coherence baseline (its model references
made once ahead, as a run makes them once a condition). Each reading three ways: without
a store (the code before), into an empty store (a split's first run) and from a full one
(every later split: the same records at the same SNRs). Medians of the repeats, seconds
per record, and their ratios; every reading checked equal to the plain one, bit for bit.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import sim  # noqa: E402
from models.base import Records  # noqa: E402
from models.classical.coherence import CoherenceDiagnoser  # noqa: E402
from models.classical.row_store import RowStore  # noqa: E402
from models.classical.spectrum_trees import SpectrumTreeDiagnoser  # noqa: E402
from models.classical.trees import TreeDiagnoser  # noqa: E402


def records_at(case: sim.Case, n: int, seed: int = 0) -> Records:
    """n records of the case's length: its healthy carrier IAS, lines and noise added."""
    x = sim.simulate(case).carrier_ias
    rng = np.random.default_rng(seed)
    t = np.arange(x.size) / case.signal.fs
    lines = 1e-3 * np.sin(2 * np.pi * rng.uniform(20.0, 300.0, (n, 1)) * t)
    signals = x + lines + 1e-4 * rng.standard_normal((n, x.size))
    references = x + 1e-4 * rng.standard_normal((n, x.size))
    op = [case.operating.input_speed_rpm, case.operating.load_torque]
    return Records(signals, case.signal.fs, np.tile(op, (n, 1)), references)


def readers(case: sim.Case) -> dict:
    coherence = CoherenceDiagnoser(case, orders=range(6, 13), record_references=True)
    return {"trees": lambda: TreeDiagnoser(case, reference=True, slip=0.02,
                                           orders=range(6, 13), scalars=True),
            "spectrum_trees": lambda: SpectrumTreeDiagnoser(case),
            # the references shared: a run makes them once a condition
            "coherence": lambda: _sharing(coherence, case)}


def _sharing(first: CoherenceDiagnoser, case) -> CoherenceDiagnoser:
    out = CoherenceDiagnoser(case, orders=range(6, 13), record_references=True)
    out.references = first._refs()
    return out


def read(diagnoser, records):
    if isinstance(diagnoser, CoherenceDiagnoser):
        return diagnoser.coherences(records)
    return diagnoser.features(records)


def timed(make, records, store):
    diagnoser = make()
    diagnoser.row_store = store
    start = time.perf_counter()
    out = read(diagnoser, records)
    return (time.perf_counter() - start) / len(records), out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--records", type=int, default=100)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    if args.records < 1 or args.repeats < 1:
        parser.error("--records and --repeats: accepted integers >= 1")
    case = sim.Case(operating=sim.Operating(input_speed_rpm=1000.0, load_torque=300.0))
    case = replace(case, signal=replace(case.signal, duration=3.2))
    records = records_at(case, args.records)
    print(f"{args.records} records of {case.signal.duration:g} s at {case.signal.fs:g} Hz, "
          f"{args.repeats} repeats; ms per record, medians")
    print("| reading | no store | empty store | full store | no / full |")
    print("|---|---:|---:|---:|---:|")
    for name, make in readers(case).items():
        read(make(), records.subset(np.arange(1)))  # compiled and references made ahead
        times = {"plain": [], "cold": [], "warm": []}
        for _ in range(args.repeats):
            with tempfile.TemporaryDirectory() as folder:
                store = RowStore(folder)
                t, plain = timed(make, records, None)
                times["plain"].append(t)
                t, cold = timed(make, records, store)
                times["cold"].append(t)
                t, warm = timed(make, records, store)
                times["warm"].append(t)
            if not (np.array_equal(plain, cold) and np.array_equal(plain, warm)):
                raise AssertionError(f"{name}: the stored readings differ from the plain")
        m = {k: 1e3 * statistics.median(v) for k, v in times.items()}
        print(f"| {name} | {m['plain']:.2f} | {m['cold']:.2f} | {m['warm']:.2f} | "
              f"{m['plain'] / m['warm']:.1f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
