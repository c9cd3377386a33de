"""How strong is each fault's own response against the noise of the schema-2 benchmark?

Run ``python experiments/fault_response_power.py --data data/benchmark_schema2.h5
[--records 120] [--out FILE.json]``.

The schema-2 benchmark sets its noise on the healthy unit's fluctuation power at the
record's condition (``--noise-on reference``): at 0 dB the noise has that power. In
schema 2 that fluctuation holds the cage's slip, the load's and the speed control's
fluctuation and gravity, so it is larger than schema 1's, and a fault's response can
stand far under it. For the file's first ``--records`` records holding one fault, the
record is simulated again from the file's config together with its healthy twin (the
same unit, condition and randomness, :func:`datasets.worker.plan_record`), and the
fault's response ``r = fluctuation(x_fault - x_twin)`` is set against the stored
reference's fluctuation power: ``10 log10(mean r^2 / P_reference)`` [dB], the fault
response's SNR at 0 dB. Printed per kind: the records, the median and the 10th and 90th
percentiles; also the record's own fluctuation power over its reference's, the rise
the noise sees. A description of the dataset, not a design choice: no split is read.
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


def fluctuation_power(x) -> float:
    x = np.asarray(x, np.float64)
    return float(np.mean((x - x.mean()) ** 2))


def response_db(path, rows) -> dict:
    """Per record of ``rows`` (one fault each): its kind, the fault response's power over
    the stored reference's [dB] and the record's own over the reference's [dB]."""
    import h5py

    import sim
    from datasets.healthy_reference import stored_config
    from datasets.worker import plan_record

    config = stored_config(path)
    out = []
    with h5py.File(path, "r") as f:
        for row in rows:
            index = int(f["records/index"][row])
            plan = plan_record(config, index)
            case = plan.case
            x = sim.simulate(case).carrier_ias
            twin = sim.simulate(case.with_faults(name=f"{case.name}-healthy")).carrier_ias
            reference = f["references"][row].astype(np.float64)
            stored = f["signals"][row].astype(np.float64)
            # The record simulated again is the stored one (float32 storage apart).
            deviation = np.abs(x - stored - f["records/nominal_speed"][row]).max()
            if deviation > 1e-6 * np.abs(x).max():
                raise RuntimeError(f"row {row}: the record simulated again differs from the "
                                   f"stored one by {deviation:.3g} rad/s")
            p_ref = fluctuation_power(reference)
            out.append({"row": int(row), "kind": case.faults[0].kind,
                        "response_db": 10 * np.log10(fluctuation_power(x - twin) / p_ref),
                        "rise_db": 10 * np.log10(fluctuation_power(stored) / p_ref)})
    return out


def by_kind(results) -> dict:
    out = {}
    for kind in FAULT_KINDS:
        mine = [r for r in results if r["kind"] == kind]
        if not mine:
            out[kind] = None
            continue
        summary = {"records": len(mine)}
        for name in ("response_db", "rise_db"):
            v = np.array([r[name] for r in mine])
            summary[name] = {"median": float(np.median(v)), "p10": float(np.percentile(v, 10)),
                             "p90": float(np.percentile(v, 90))}
        out[kind] = summary
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", required=True)
    parser.add_argument("--records", type=int, default=120,
                        help="single-fault records to simulate again (the file's first)")
    parser.add_argument("--out", default=None)
    args = parser.parse_args(argv)
    check_data_file(parser, args.data)
    import h5py

    with h5py.File(args.data, "r") as f:
        if "references" not in f:
            print(f"fault_response_power: error: {args.data} holds no references (accepted "
                  "a schema-2 file made with dataset.reference=true)", file=sys.stderr)
            return 2
        single = np.flatnonzero(f["labels/kinds"][:].sum(axis=1) == 1)[:args.records]
    results = response_db(args.data, single)
    summary = by_kind(results)
    for kind, s in summary.items():
        if s is None:
            continue
        r, q = s["response_db"], s["rise_db"]
        print(f"{kind:18s} {s['records']:4d} records: response {r['median']:+6.1f} dB "
              f"({r['p10']:+.1f} to {r['p90']:+.1f}) re the healthy reference's power; the "
              f"record's own {q['median']:+.2f} dB")
    if args.out:
        Path(args.out).write_text(json.dumps({"by_kind": summary, "records": results},
                                             indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
