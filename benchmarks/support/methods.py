"""The diagnosers a benchmark run scores, built and prepared: the methods of
``--methods``, a ``train.py`` checkpoint's CNN read as the run reads records, and the
splits that checkpoint must be tested on.

:func:`methods` builds the diagnosers (the CNN loaded by :func:`loaded_cnn`, or an
ensemble of several checkpoints' CNNs); :func:`checkpoint_splits` reads the splits of a
checkpoint's run and refuses one trained on another file or split;
:func:`takes_any_length` refuses ``--cnn-whole`` for a network of fixed input length;
:func:`tune_trees` chooses the trees' hyperparameters on the validation records
(``--trees-tune``). Used by ``benchmarks/diagnosis.py`` and ``benchmarks/encoder_axis.py``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from benchmarks.support.noise import noisy
from models.base import Records


def checkpoint_splits(checkpoint, data_path, by: str = "record") -> dict:
    """The splits of the ``train.py`` run a checkpoint comes from.

    A checkpoint was chosen on its run's validation split and trained on its
    training split, so the benchmark must test it on that run's test split
    only (and fit the baselines on the rest): any other split would put some
    of the CNN's training records in the test set. ``train.py`` writes
    ``splits.json`` in the run directory, next to ``checkpoints/``.
    """
    run = Path(checkpoint).resolve().parent.parent
    path = run / "splits.json"
    if not path.is_file():
        raise ValueError(f"--cnn-checkpoint {checkpoint}: no splits.json in {run}; the CNN "
                         "can only be tested on the test split of the run that trained it")
    saved = json.loads(path.read_text())
    if [Path(q).resolve() for q in saved["paths"]] != [Path(data_path).resolve()]:
        raise ValueError(f"--cnn-checkpoint {checkpoint} was trained on {saved['paths']}, "
                         f"not on --data {data_path}")
    if saved.get("by", "record") != by:
        raise ValueError(f"{checkpoint}: its run split the records by {saved.get('by')!r}; "
                         f"accepted a run with data.split.by={by}")
    return {k: np.asarray(saved[k], dtype=np.int64) for k in ("train", "val", "test")}


def takes_any_length(checkpoint) -> None:
    """Raise ValueError unless the checkpoint's network takes inputs of any length."""
    from models.learned.cnn_diagnoser import CNNDiagnoser

    fixed = CNNDiagnoser.from_checkpoint(checkpoint, device="cpu").model_.fixed_length
    if fixed is not None:
        raise ValueError(f"--cnn-whole: {checkpoint} takes inputs of exactly {fixed} samples "
                         "(its spectral branch has no spectrum_segment); use --cnn-hop, or "
                         "train with model=wdcnn_welch")


def loaded_cnn(checkpoint, args):
    """A checkpoint's CNN, set to read records as ``--cnn-hop`` / ``--cnn-whole`` say."""
    from models.learned.cnn_diagnoser import CNNDiagnoser

    cnn = CNNDiagnoser.from_checkpoint(checkpoint)
    if args.cnn_hop:  # every window of the network's input length, each whole record
        cnn.length, cnn.window, cnn.hop = None, cnn.input_length_, args.cnn_hop
    if args.cnn_whole:  # each whole record, one input
        cnn.length, cnn.window, cnn.whole = None, None, True
    return cnn


def methods(case, args, checkpoints=(), references: bool = False, orders=None,
            trees_orders=()):
    """The diagnosers of ``--methods``. ``references``: the records carry their healthy
    references (the trees read their change against it, the coherence baseline each
    record against its own); ``orders``: the waviness orders the dataset draws, which the
    coherence baseline's signatures span (None: the seed paper's order 8 alone);
    ``trees_orders``: those whose lines the trees read (``--trees-orders``); a
    checkpoint's CNN is read by :func:`loaded_cnn`."""
    from models.classical.coherence import CoherenceDiagnoser
    from models.classical.envelope import EnvelopeDiagnoser
    from models.classical.spectrum_trees import SpectrumTreeDiagnoser
    from models.classical.trees import TreeDiagnoser
    from models.learned.cnn_diagnoser import CNNDiagnoser
    from models.learned.cnn_ensemble import CNNEnsemble

    def cnn():  # loaded only when asked for: the baselines may run beside its training
        if len(checkpoints) > 1:
            return CNNEnsemble([loaded_cnn(c, args) for c in checkpoints])
        if checkpoints:
            return loaded_cnn(checkpoints[0], args)
        return CNNDiagnoser(window=args.window, hop=args.window // 2, epochs=args.epochs,
                            seed=args.seed)

    build = {"cnn": cnn,
             "coherence": lambda: CoherenceDiagnoser(
                 case, nperseg=args.nperseg, threshold=args.threshold, orders=orders,
                 record_references=references),
             "envelope": lambda: EnvelopeDiagnoser(
                 case, threshold=args.threshold,
                 reference=references and args.envelope_reference),
             "trees": lambda: TreeDiagnoser(
                 case, threshold=args.threshold, reference=references, random_state=args.seed,
                 slip=args.trees_slip, orders=trees_orders, scalars=args.trees_scalars),
             "spectrum_trees": lambda: SpectrumTreeDiagnoser(
                 case, threshold=args.threshold, reference=references, random_state=args.seed)}
    built = {name: build[name]() for name in args.methods}
    store = getattr(args, "readings_store", None)
    if store is not None:
        from models.classical.row_store import RowStore

        for diagnoser in built.values():
            if hasattr(diagnoser, "row_store"):
                diagnoser.row_store = RowStore(store)
    return built


def tune_trees(trees, data, train, val, snr, args, power, label) -> dict:
    """``--trees-tune``: the trees' hyperparameters chosen from
    :data:`models.classical.trees.DEFAULT_GRID` by the exact match on the validation
    records (:meth:`TreeDiagnoser.tune`), the fit records and those with noise at ``snr``
    from the streams they get when scored (the matched fit's, the CNN's validation's);
    the chosen values then serve at every SNR. The trees are left unfitted (``refit=False``):
    the run fits them next, at every SNR or once, and a fit here would be thrown away.
    Returns what the results record."""
    from models.classical.trees import DEFAULT_GRID

    def labelled(ids):
        return {"kinds": data["kinds"][ids], "contributions": data["contributions"][ids]}

    trees.tune(noisy(Records.from_arrays(data, train), snr, args.seed + 3, train, power(train)),
               labelled(train),
               noisy(Records.from_arrays(data, val), snr, args.seed + 2, val, power(val)),
               labelled(val), grid=DEFAULT_GRID, refit=False)
    print(f"  {label:9s} trees tuned on {len(val)} validation records at {snr} dB: "
          f"{trees.best_params_}", flush=True)
    return {"snr_db": snr, "grid": {k: list(v) for k, v in DEFAULT_GRID.items()},
            "candidates": trees.tuning_, "chosen": trees.best_params_,
            "n_fit": int(len(train)), "n_validation": int(len(val))}


def add_baseline_arguments(parser) -> None:
    """The options that set how the baselines read records, shared by every script that
    builds them with :func:`methods` (checked by :func:`baseline_argument_error`)."""
    parser.add_argument("--nperseg", type=int, default=1024,
                        help="the coherence baseline's segment length [samples]")
    parser.add_argument("--envelope-reference", action="store_true",
                        help="the envelope baseline reads each record against its healthy "
                             "reference too, where the file holds references (the "
                             "schema-2.1 benchmark's)")
    parser.add_argument("--coherence-orders", choices=("paper", "dataset"), default="paper",
                        help="the coherence baseline's waviness signatures: the seed paper's "
                             "order 8 alone (default, the benchmark of record's), or every "
                             "order the file's records draw")
    parser.add_argument("--trees-orders", choices=("none", "dataset"), default="none",
                        help="the trees read the lines of every waviness order the file's "
                             "records draw too (the schema-2.1 benchmark's), or none")
    parser.add_argument("--trees-slip", type=float, default=0.0,
                        help="the trees look for each line within this fraction of its "
                             "frequency (the schema-2.1 benchmark's 0.02); 0: +-1 bin")
    parser.add_argument("--trees-scalars", action="store_true",
                        help="the trees read the mean speed, log rms and load torque too")
    parser.add_argument("--readings-store", type=Path, default=None, metavar="DIR",
                        help="keep each record's readings of the trees, the spectrum trees "
                             "and the coherence baseline in DIR, and read those another "
                             "run kept there (a benchmark's folds read the same records): "
                             "the same figures, bit for bit "
                             "(models.classical.row_store.RowStore)")
    parser.add_argument("--trees-tune", type=float, default=None, metavar="SNR",
                        help="choose the trees' hyperparameters on the validation records "
                             "with noise at this SNR [dB] (inf: clean), once a split; "
                             "needs --baselines-fit-on train")


def baseline_argument_error(args) -> str | None:
    """What is wrong with :func:`add_baseline_arguments`' options, in one line; None."""
    if not 0 <= args.trees_slip < 0.5:
        return f"--trees-slip {args.trees_slip:g}: accepted a fraction in [0, 0.5)"
    if args.nperseg < 16:
        return f"--nperseg {args.nperseg}: accepted an integer >= 16 [samples]"
    return None


def read_orders(data: dict, path, args) -> None:
    """Put the waviness orders the baselines read into ``data`` (``orders``: the coherence
    baseline's, None for the seed paper's; ``trees_orders``: the trees').

    Raises
    ------
    ValueError
        ``--trees-orders dataset`` on a file that stores no drawn orders.
    """
    from benchmarks.support.dataset_file import drawn_orders

    data["orders"] = drawn_orders(path) if args.coherence_orders == "dataset" else None
    data["trees_orders"] = ()
    if args.trees_orders == "dataset":
        data["trees_orders"] = drawn_orders(path)
        if data["trees_orders"] is None:
            raise ValueError(f"--trees-orders dataset: {path} stores no drawn waviness orders "
                             "(accepted a schema-2 file made by the generator)")

