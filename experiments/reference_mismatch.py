"""How much a network that reads a healthy reference loses when the baseline is not exact.

Run ``python experiments/reference_mismatch.py --data data/benchmark.h5 --checkpoint
outputs/benchmark/train_reference/checkpoints/best.pt [--load-factor 1 0.95 1.05]
[--speed-factor 1 0.98 1.02] [--snr inf 0]``.

The reference a checkpoint carries (:mod:`datasets.healthy_reference`) is the
simulated healthy gearbox at each record's exact operating condition, so a
healthy record matches it to float32 rounding. A plant's baseline would not:
it is measured at a load and a speed only near the record's. For each
``--load-factor`` and then each ``--speed-factor`` (the other left at 1), the
healthy gearbox is simulated at every condition with its load torque or
input speed scaled by that factor, the result stands in for the checkpoint's
reference, and the network is scored on its ``train.py`` run's validation
split (``--split test`` once the network is chosen), read whole as
``benchmarks/diagnosis.py --cnn-whole`` reads it, with the checkpoint's
thresholds: the exact match and the inner-race waviness AUROC, clean and at
each ``--snr``, with the noise ``diagnosis.py`` adds. Factor 1 rebuilds the
checkpoint's own reference. ``--out`` writes the figures as JSON.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.misses import (  # noqa: E402
    checkpoint_parser,
    parse_checkpoint_arguments,
    snr_key,
    split_reader,
    write_json,
)
from benchmarks.support.noise import noisy  # noqa: E402

INNER_WAVINESS = 0
"""Column of distributed_inner in sim.FAULT_KINDS."""


def mismatched_reference(path, reference, load_factor: float = 1.0,
                         speed_factor: float = 1.0):
    """``reference`` with each condition's spectrum simulated at load x ``load_factor`` and
    input speed x ``speed_factor`` (the data file's config), keyed by the nominal condition."""
    from datasets.healthy_reference import HealthyReference, stored_config

    config = stored_config(path)
    moved = reference.conditions * [speed_factor, load_factor]
    made = HealthyReference.simulate(config, moved, reference.record_spectrum,
                                     reference.order_domain, reference.samples_per_rev)
    return HealthyReference(reference.conditions, made.spectra, reference.record_spectrum,
                            reference.order_domain, reference.samples_per_rev)


def scores(cnn, records, kinds) -> dict:
    """Exact match and inner-race waviness AUROC of the diagnoser on ``records``."""
    from sklearn.metrics import roc_auc_score

    diagnosis = cnn.predict(records)
    return {"exact_match": float((diagnosis.kinds == kinds).all(axis=1).mean()),
            "inner_waviness_auroc": float(roc_auc_score(kinds[:, INNER_WAVINESS],
                                                        diagnosis.scores[:, INNER_WAVINESS]))}


def _factor(name: str, value: float) -> float:
    if not (math.isfinite(value) and 0.5 <= value <= 2.0):
        raise ValueError(f"--{name} {value}: accepted factors 0.5 to 2")
    return value


def main(argv=None) -> int:
    parser = checkpoint_parser(__doc__.splitlines()[0], "a train.py run's best.pt, trained "
                               "with data.healthy_reference")
    parser.add_argument("--load-factor", type=float, nargs="+", default=[1.0, 0.95, 1.05])
    parser.add_argument("--speed-factor", type=float, nargs="+", default=[0.98, 1.02])
    args = parse_checkpoint_arguments(parser, argv)
    try:
        variants = [("load", _factor("load-factor", f)) for f in args.load_factor] + \
            [("speed", _factor("speed-factor", f)) for f in args.speed_factor]
    except ValueError as err:
        parser.error(str(err))

    from models.base import Records

    cnn, rows, data = split_reader(args)
    if cnn.healthy_reference is None:
        parser.error(f"--checkpoint {args.checkpoint}: its network reads no healthy "
                     "reference (train with data.healthy_reference=true)")
    own = cnn.reference()
    kinds = np.asarray(data["kinds"]) > 0.5
    inputs = {snr: noisy(Records.from_arrays(data), snr, args.seed + 1, rows)
              for snr in args.snr}
    results = []
    for which, factor in variants:
        cnn.healthy_reference = mismatched_reference(
            args.data, own, **{f"{which}_factor": factor})
        row = {"changed": which, "factor": factor,
               "by_snr_db": {snr_key(snr): scores(cnn, records, kinds)
                             for snr, records in inputs.items()}}
        results.append(row)
        cells = "  ".join(f"{k} dB: exact {v['exact_match']:.3f}, inner-race waviness AUROC "
                          f"{v['inner_waviness_auroc']:.3f}" for k, v in row["by_snr_db"].items())
        print(f"{which} x {factor:g}: {cells}", flush=True)
    write_json(args.out, {"split": args.split, "variants": results})
    return 0

if __name__ == "__main__":
    sys.exit(main())
