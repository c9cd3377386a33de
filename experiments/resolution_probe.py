"""How much a record's own resolution tells a classical classifier about the race wavinesses.

``python experiments/resolution_probe.py --data data/benchmark.h5 [--n 2400] [--snr-db 0]
[--split-seed 0]``

Reads only the training split of ``train.py``'s record split of the file
(``data.split`` defaults, seed ``--split-seed``: the benchmark run's), its
first ``--n`` records, so that no validation or test record of that run
informs a design choice; fits on 70 % of them and scores on the other 30 %.
Each record is put in the order domain with noise at ``--snr-db`` exactly as
``train.py`` serves it (:class:`datasets.torch_dataset.IASDataset`), and
gives three log spectra of orders up to 64:

- ``segments``: the mean of the log spectra of 2048-sample segments every 256
  samples of its 2560-sample centre crop (bins of 0.5 orders: what
  ``model=wdcnn_welch``'s spectral branch reads in training);
- ``crop``: that crop's own log spectrum zero-padded to 8192 samples (bins of
  1/8 order, the crop's resolution 0.4 orders);
- ``whole``: the whole record's (0.2-0.4 orders; ``data=benchmark_spectrum``).

Per race-waviness kind, sklearn's ``HistGradientBoostingClassifier`` on
each set, and its AUROC on the held-out 30 %. A probe, not a diagnoser: it
says which input carries more of what tells a race waviness apart.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from datasets.features import record_log_spectrum  # noqa: E402
from datasets.splits import split_records  # noqa: E402
from datasets.torch_dataset import IASDataset  # noqa: E402
from experiments.data_file import check_data_file  # noqa: E402
from models.learned.cnn1d import WDCNN  # noqa: E402

KINDS = {"distributed_inner": 0, "distributed_outer": 1}
CROP, NFFT, BINS = 2560, 8192, 512


def spectra(path, records, snr_db: float, noise_seed: int = 1) -> dict:
    """The three feature sets (see the module docstring) and the kinds of ``records``."""
    spec = {"nfft": NFFT, "bins": BINS, "floor_db": -60.0}
    ds = IASDataset(path, records, length=CROP, crop="center", snr_db=snr_db,
                    noise_seed=noise_seed, order_domain=True, samples_per_rev=1024,
                    normalize="standardize", record_spectrum=spec)
    welch = WDCNN(spectrum_bins=BINS // 4, spectrum_segment=2048, spectrum_hop=256)
    out = {"segments": [], "crop": [], "whole": [], "kinds": []}
    for i in range(len(ds)):
        item = ds[i]
        crop = item["signal"][0].numpy()
        with torch.no_grad():
            out["segments"].append(welch.log_spectrum(item["signal"][None])[0, 0].numpy())
        out["crop"].append(record_log_spectrum(crop, **spec))
        out["whole"].append(item["record_spectrum"].numpy())
        out["kinds"].append(item["kinds"].numpy())
    return {k: np.asarray(v) for k, v in out.items()}


def fit_rows(n: int, fit_fraction: float = 0.7) -> np.ndarray:
    """(n,) bool: the first rows, which a probe fits on (the rest it scores)."""
    return np.arange(n) < int(fit_fraction * n)


def probe(features: dict, fit_fraction: float = 0.7, seed: int = 0) -> dict:
    """AUROC per kind and feature set of a gradient-boosted classifier, fit on the first rows.

    ``features``: ``kinds`` (n, 6) and any number of named (n, m) feature sets.
    """
    from sklearn.ensemble import HistGradientBoostingClassifier
    from sklearn.metrics import roc_auc_score

    fit = fit_rows(len(features["kinds"]), fit_fraction)
    out = {}
    for kind, k in KINDS.items():
        y = np.asarray(features["kinds"])[:, k]
        for name in (key for key in features if key != "kinds"):
            model = HistGradientBoostingClassifier(max_iter=300, learning_rate=0.05,
                                                   random_state=seed)
            model.fit(features[name][fit], y[fit])
            score = model.predict_proba(features[name][~fit])[:, 1]
            out[(kind, name)] = float(roc_auc_score(y[~fit], score))
    return out


def auroc_table(scores: dict, names, headers=None) -> str:
    """A Markdown table of :func:`probe`'s ``scores``: a row per kind, a column per name
    (headed by ``headers``, default the names)."""
    rows = ["| kind | " + " | ".join(headers or names) + " |", "|---|" + "---:|" * len(names)]
    rows += [f"| {kind} | " + " | ".join(f"{scores[(kind, n)]:.3f}" for n in names) + " |"
             for kind in KINDS]
    return "\n".join(rows)


def training_split_arguments(description: str, snr_db: float | None, snr_help: str):
    """The parser of a probe that reads the first ``--n`` records of the training split."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--data", required=True, help="a dataset file (the benchmark's)")
    parser.add_argument("--n", type=int, default=2400, help="training-split records read")
    parser.add_argument("--snr-db", type=float, default=snr_db, help=snr_help)
    parser.add_argument("--split-seed", type=int, default=0, help="train.py's data.split.seed")
    return parser


def training_split_records(parser, args) -> np.ndarray:
    """The first ``args.n`` records (sorted) of train.py's training split of ``args.data``;
    refused before any work: fewer than 20 records by the parser, a bad file as the
    product refuses it (:func:`experiments.data_file.check_data_file`: one line, exit 2)."""
    if args.n < 20:
        parser.error(f"--n {args.n}: accepted at least 20 records")
    check_data_file(parser, args.data)
    train = split_records(args.data, fractions=(0.7, 0.15, 0.15), seed=args.split_seed)["train"]
    return np.sort(train)[:args.n]


def main(argv=None) -> int:
    parser = training_split_arguments(__doc__.splitlines()[0], 0.0, "noise [dB]")
    args = parser.parse_args(argv)
    records = training_split_records(parser, args)
    features = spectra(args.data, records, args.snr_db)
    scores = probe(features)
    print(f"{records.size} training-split records at {args.snr_db:g} dB (fit on 70 %, AUROC "
          "on 30 %)\n")
    print(auroc_table(scores, ("segments", "crop", "whole"),
                      ("segments (0.5 order)", "crop, zero-padded", "whole record")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
