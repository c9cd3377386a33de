"""Whether the phase of the ball-pass lines tells inner-race waviness better than their level.

Run ``python experiments/phase_probe.py --data data/benchmark.h5 [--n 2400] [--snr-db 0]``.

Inner-race waviness whose lines fall on the healthy bearing's (the inner-race
ball-pass order and its harmonics) adds a component to each line at a phase
of its own. Against a known healthy line a component in quadrature barely
changes the line's level, so a diagnoser that reads levels (spectra, the
healthy reference's residual) cannot see it; the phase can. A real bearing's
cage slips, so a line's phase against the carrier's encoder is not the same
from one record to the next, but its harmonics keep their phases against the
fundamental: ``X_k conj(X_1 / |X_1|)^k`` does not change when the cage angle
does (*phase coupling*). The simulator starts every record at the same cage
angle, so the lines' absolute phases are also the same at a condition, which
no measurement would give.

On the first ``--n`` records of the benchmark run's **training** split only
(``train.py``'s split, seed 0), with the noise of the data pipeline
(``IASDataset``, noise seed 1), each whole record in the order domain (1024
samples per carrier revolution), the complex amplitude of the first
``--lines`` (default :data:`LINES`) harmonics of the ball-pass order under a
Hann window.
Gradient-boosted trees (fit on the first 70 %, AUROC on the rest) on three
feature sets, each against the healthy records' mean at the record's
condition (fit rows only), with the speed and the load:

- ``level``: the lines' levels [dB];
- ``level + coupling``: and their phase coupling (real and imaginary parts);
- ``level + absolute phase``: and the complex amplitudes themselves
  (possible in simulation only).

``--beside KIND`` fits and scores on the records that hold ``KIND`` only
(e.g. ``localized_inner``: an inner-race spall, whose lines fall on the same
orders), ``--without KIND`` on the others.

With ``--checkpoint RUN/checkpoints/best.pt`` it asks instead whether the
lines add anything to a trained network: on that run's **validation** split,
with the noise ``benchmarks/misses.py`` adds, the network's scores for each
race waviness read whole (ranked as they are, then through gradient-boosted
trees on their logit alone, with the lines' levels, and with their coupling
too; 5-fold cross-validation), the references taken from one clean healthy
training-split record at each condition.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from experiments.data_file import check_data_file  # noqa: E402
from experiments.level_probe import healthy_reference  # noqa: E402
from experiments.resolution_probe import (  # noqa: E402
    KINDS,
    auroc_table,
    fit_rows,
    probe,
    training_split_arguments,
    training_split_records,
)
from sim import FAULT_KINDS  # noqa: E402

SAMPLES_PER_REV = 1024
LINES = 6
NAMES = ("level", "level + coupling", "level + absolute phase")
STACKED = ("network", "trees on its logit", "+ level", "+ level + coupling")


def ball_pass_order(case) -> float:
    """The planet bearing's inner-race ball-pass order [carrier orders] (Appendix A)."""
    from sim.kinematics import characteristic_frequencies

    f = characteristic_frequencies(case.gearbox, case.bearing, case.operating)
    return f.bpfi / f.carrier


def line_amplitudes(y, orders, samples_per_rev: int = SAMPLES_PER_REV) -> np.ndarray:
    """Complex amplitudes (len(orders),) of an order-domain signal's lines, Hann window.

    A line ``A cos(2 pi o m / samples_per_rev + phi)`` over many revolutions
    reads ``A / 2 exp(i phi)`` at order ``o``.
    """
    y = np.asarray(y, float)
    m = np.arange(y.size)
    w = np.hanning(y.size)
    basis = np.exp(-2j * np.pi * np.outer(orders, m) / samples_per_rev)
    return basis @ (w * (y - y.mean())) / w.sum()


def record_lines(measured, clean, fs: float, orders) -> np.ndarray:
    """:func:`line_amplitudes` of an IAS record as measured [rad/s], resampled to the
    order domain at the angles its clean IAS integrates to.

    The true carrier angle, which a simulation has and the probe's documented numbers
    were measured with; the data pipeline (:class:`datasets.preprocess.Preprocessor`)
    takes the measured record's own angle instead, as a deployed diagnoser must.
    """
    from sim.analysis import angular_resample

    return line_amplitudes(angular_resample(measured, clean, fs, SAMPLES_PER_REV)[1], orders)


def phase_coupling(z) -> np.ndarray:
    """(n, k - 1) ``z_k conj(z_1 / |z_1|)^k`` for k = 2.. of (n, k) harmonic amplitudes:
    unchanged by a shift of the angle the harmonics go with."""
    z = np.asarray(z, complex)
    u = z[:, :1] / np.abs(z[:, :1])
    return z[:, 1:] * np.conj(u) ** np.arange(2, z.shape[1] + 1)


def amplitudes(path, records, snr_db: float | None, noise_seed: int = 1,
               lines: int = LINES) -> dict:
    """``lines`` (n, ``lines``) complex amplitudes of each record's ball-pass harmonics,
    ``kinds``, ``operating`` (n, 2) [rpm, N m] and each record's ``condition`` (an id)."""
    from datasets.healthy_reference import stored_config
    from datasets.torch_dataset import IASDataset

    orders = ball_pass_order(stored_config(path).base_case()) * np.arange(1, lines + 1)
    ds = IASDataset(path, records, snr_db=snr_db, noise_seed=noise_seed)
    lines = []
    for record in ds.records:
        clean, measured = ds.measured(int(record))
        lines.append(record_lines(measured, clean, ds.fs, orders))
    operating = np.column_stack([ds.table.input_speed_rpm[ds.records],
                                 ds.table.load_torque[ds.records]])
    return {"lines": np.array(lines), "kinds": ds.table.kinds[ds.records] > 0,
            "operating": operating,
            "condition": np.unique(operating, axis=0, return_inverse=True)[1].ravel()}


def feature_sets(s: dict, fit) -> dict:
    """The three feature sets of the module docstring; references from ``fit`` rows only."""
    healthy = np.asarray(fit) & ~s["kinds"].any(axis=1)

    def against_reference(values):
        return values - healthy_reference(values, s["condition"], healthy)

    level = against_reference(20.0 * np.log10(np.abs(s["lines"])))
    coupling = phase_coupling(s["lines"])
    coupling = against_reference(coupling.real) + 1j * against_reference(coupling.imag)
    absolute = against_reference(s["lines"].real) + 1j * against_reference(s["lines"].imag)
    base = np.hstack([level, s["operating"]])
    return {"level": base,
            "level + coupling": np.hstack([base, coupling.real, coupling.imag]),
            "level + absolute phase": np.hstack([base, absolute.real, absolute.imag])}


def stacked_auroc(scores, features: dict, kinds, folds: int = 5, seed: int = 0) -> dict:
    """AUROC per race kind of a network's ``scores`` (n, 6) ranked as they are and of
    gradient-boosted trees (``folds``-fold cross-validated) on their logit with each of
    ``features`` ({name: (n, m)}; an empty array for the logit alone) beside it."""
    from sklearn.ensemble import HistGradientBoostingClassifier
    from sklearn.metrics import roc_auc_score
    from sklearn.model_selection import StratifiedKFold, cross_val_predict

    p = np.clip(np.asarray(scores, float), 1e-6, 1.0 - 1e-6)
    logit = np.log(p / (1.0 - p))
    cv = StratifiedKFold(folds, shuffle=True, random_state=seed)
    out = {}
    for kind, k in KINDS.items():
        y = np.asarray(kinds)[:, k]
        out[(kind, "network")] = float(roc_auc_score(y, p[:, k]))
        for name, extra in features.items():
            trees = HistGradientBoostingClassifier(max_iter=200, learning_rate=0.05,
                                                   random_state=seed)
            x = np.hstack([logit[:, [k]], np.asarray(extra).reshape(len(y), -1)])
            q = cross_val_predict(trees, x, y, cv=cv, method="predict_proba")[:, 1]
            out[(kind, name)] = float(roc_auc_score(y, q))
    return out


def network_and_lines(data_path, checkpoint, snr_db: float, seed: int = 0) -> dict:
    """The checkpoint's validation-split scores read whole at ``snr_db`` (misses.py's
    noise; ``math.inf``: clean) and their :func:`stacked_auroc` with the lines' level and
    coupling."""
    import argparse

    import h5py
    from misses import split_reader

    from benchmarks.support.methods import checkpoint_splits
    from benchmarks.support.noise import noisy
    from datasets.healthy_reference import stored_config
    from datasets.store import load_arrays
    from models.base import Records

    cnn, rows, data = split_reader(argparse.Namespace(data=data_path, checkpoint=checkpoint,
                                                      split="val"))
    records = noisy(Records.from_arrays(data), snr_db, seed + 1, rows)
    scores, _ = cnn.record_outputs(records)
    orders = ball_pass_order(stored_config(data_path).base_case()) * np.arange(1, LINES + 1)

    lines = np.array([record_lines(x, c, data["fs"], orders)
                      for x, c in zip(records.signals, data["signals"], strict=True)])
    condition = np.unique(data["operating"], axis=0, return_inverse=True)[1].ravel()
    train = np.sort(checkpoint_splits(checkpoint, data_path)["train"])
    with h5py.File(data_path, "r") as f:
        healthy = train[f["labels/kinds"][:][train].sum(axis=1) == 0]
        train_operating = np.column_stack([f["operating/input_speed_rpm"][:][healthy],
                                           f["operating/load_torque"][:][healthy]])
    reference = np.empty_like(lines)
    for c in np.unique(condition):
        at = data["operating"][condition == c][0]
        row = healthy[np.flatnonzero((train_operating == at).all(axis=1))[0]]
        clean = load_arrays(data_path, [row])["signals"][0]
        reference[condition == c] = record_lines(clean, clean, data["fs"], orders)
    level = 20.0 * np.log10(np.abs(lines) / np.abs(reference))
    coupling = phase_coupling(lines) - phase_coupling(reference)
    features = {"trees on its logit": np.empty((len(rows), 0)),
                "+ level": np.hstack([level, data["operating"]]),
                "+ level + coupling": np.hstack([level, coupling.real, coupling.imag,
                                                 data["operating"]])}
    return stacked_auroc(scores, features, data["kinds"] > 0.5, seed=seed)


def main(argv=None) -> int:
    parser = training_split_arguments(__doc__.splitlines()[0], None, "noise [dB]; default: clean")
    parser.add_argument("--checkpoint", help="a train.py run's best.pt: stack the lines onto "
                        "its network's validation scores instead")
    parser.add_argument("--lines", type=int, default=LINES,
                        help="ball-pass harmonics read (without --checkpoint)")
    only = parser.add_mutually_exclusive_group()
    only.add_argument("--beside", choices=FAULT_KINDS,
                      help="fit and score on the records holding this kind only (the "
                           "references still from all fit rows; without --checkpoint)")
    only.add_argument("--without", choices=FAULT_KINDS,
                      help="fit and score on the records without this kind only")
    args = parser.parse_args(argv)
    if args.lines < 2:
        parser.error(f"--lines {args.lines}: accepted at least 2 (the coupling needs two)")
    if args.checkpoint:
        if not Path(args.checkpoint).is_file():
            parser.error(f"--checkpoint {args.checkpoint}: no such file")
        check_data_file(parser, args.data)
        snr = math.inf if args.snr_db is None else args.snr_db
        scores = network_and_lines(args.data, args.checkpoint, snr)
        level = "clean" if math.isinf(snr) else f"{snr:g} dB"
        print(f"validation split, {level}, read whole (AUROC; trees 5-fold cross-validated)\n")
        print(auroc_table(scores, STACKED))
        return 0
    records = training_split_records(parser, args)
    s = amplitudes(args.data, records, args.snr_db, lines=args.lines)
    features = {**feature_sets(s, fit_rows(records.size)), "kinds": s["kinds"]}
    where = ""
    if args.beside or args.without:
        holds = s["kinds"][:, FAULT_KINDS.index(args.beside or args.without)]
        rows = holds if args.beside else ~holds
        features = {name: values[rows] for name, values in features.items()}
        where = (f", {rows.sum()} of them " + ("holding " if args.beside else "without ")
                 + (args.beside or args.without))
    scores = probe(features)
    snr = "clean" if args.snr_db is None else f"{args.snr_db:g} dB"
    print(f"{records.size} training-split records{where}, {snr}, {args.lines} lines (fit on "
          "70 %, AUROC on 30 %)\n")
    print(auroc_table(scores, NAMES))
    return 0


if __name__ == "__main__":
    sys.exit(main())
