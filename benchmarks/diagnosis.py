"""The CNN against the coherence and envelope baselines, on one test split.

``python benchmarks/diagnosis.py --data data/small.h5 [--cnn-checkpoint RUN/checkpoints/best.pt]
[--cnn-operating-checkpoint RUN2/checkpoints/best.pt]``

Every method sees the same records: fitted on the training split (the CNN
either trained here with :class:`models.learned.cnn_diagnoser.CNNDiagnoser`, which
picks its epoch on a validation part of that split, or loaded from a
``train.py`` checkpoint, in which case the splits are that run's own,
``splits.json``, and the baselines fit on its training and validation
records), then scored on the test split (with ``--cnn-hop``, a checkpoint's CNN
averages its scores over every window of its input length in each record;
with ``--cnn-whole``, a network that takes any length, such as
``model=wdcnn_welch``, reads each whole record at once; with
``--cnn-ensemble-with``, checkpoints of runs on the same split are averaged,
:mod:`models.learned.cnn_ensemble`), clean and at each
SNR (white noise at that SNR on the power of each record's IAS
fluctuation, :func:`datasets.features.add_noise`, seeded per record; with
``--noise-on healthy``, on the healthy gearbox's at the record's condition,
:class:`datasets.noise_floor.NoiseFloor`: a sensor's floor, which does not
grow with the faults),
and, at the same SNRs, on the records whose operating conditions lie above the
training range (a split by operating condition; the methods are refitted on its training
part, or, with ``--cnn-operating-checkpoint``, the CNN is a ``train.py`` run
split by operating condition, tested on that run's test split, and the
baselines fit on its training and validation records). At each SNR the
baselines are fitted again on their fit records with noise at that SNR (from
a stream of their own; ``--baselines-fit clean``: once, on the clean records), as
the CNN learned its noise in training: otherwise thresholds set on clean records
would be judged on noisy ones. Writes
``results.md``, ``results.json`` (each row with its provenance,
:func:`benchmarks.support.provenance.provenance`: the commit,
the sha256 of the checkpoints scored and of their runs' ``splits.json``) and
``accuracy_vs_snr.png`` into ``--out``
and prints the table. Inference time is wall time per record
of ``predict`` (the coherence baseline's includes simulating its references
at conditions it has not met yet). A ``--data`` file that is not a whole dataset
file with finite samples (:func:`datasets.file_check.check_dataset_file`) is refused
before any work: one line on stderr, exit code 2. With ``--measured``, the records the
encoder measures are kept beside the data file, in ``<data>.measured/``, and the next
run reads them there; a changed file, encoder setting or measuring code misses that
cache and measures again (:func:`datasets.measurement.measure_file`).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.support.adapted import CNN_ROWS, adapted_row, runs_of  # noqa: E402
from benchmarks.support.dataset_file import (  # noqa: E402
    drawn_orders,  # noqa: F401  (the tests read it here)
    measure_through_encoder,
)
from benchmarks.support.methods import (  # noqa: E402
    add_baseline_arguments,
    baseline_argument_error,
    checkpoint_splits,
    methods,
    read_orders,
    takes_any_length,
    tune_trees,
)
from benchmarks.support.noise import fluctuation_power, noisy  # noqa: E402
from benchmarks.support.provenance import (  # noqa: E402
    commit_state,  # noqa: F401  (benchmarks/seed_spread.py and the tests read it here)
    provenance,
)
from benchmarks.support.report import figure, table  # noqa: E402
from benchmarks.support.thresholds import (  # noqa: E402
    calibrated,
    threshold_check,
    threshold_criterion,
)
from datasets.file_check import DatasetFileError, check_dataset_file  # noqa: E402
from datasets.noise_floor import NOISE_ON, NoiseFloor  # noqa: E402
from datasets.splits import split_records  # noqa: E402
from datasets.store import load_arrays  # noqa: E402
from models.base import THRESHOLD_CRITERIA, Records  # noqa: E402
from models.metrics import evaluate, mcnemar_exact  # noqa: E402

BASELINES_FIT = ("matched", "clean")
"""What the baselines fit on (``--baselines-fit``): noise at each scored SNR, or clean."""


NOISE_ON_BENCHMARK = (*NOISE_ON, "reference", "vibration")
"""What the SNR is set on (``--noise-on``): each record's own fluctuation power, the
healthy gearbox's at its condition (:class:`datasets.noise_floor.NoiseFloor`), or its
own healthy reference's (schema-2 files with references: a sensor's floor at its unit
and condition), or that true reference's power above a cut (``vibration``:
:func:`datasets.features.vibration_power`, the schema-2.1 benchmark's axis)."""


MATCHED = "matched"
"""``--cnn-tune-snr matched``: the CNN's thresholds re-tuned at each scored SNR."""


def decide_jointly(cnn, val_scores, val_kinds, val_units, args) -> dict:
    """``--cnn-joint``: whether the CNN decides its compound set jointly at this SNR.

    :func:`models.learned.joint.joint_check` on the validation scores (halves by unit,
    per-kind thresholds by ``--threshold``); where the joint decision wins, one fitted on
    every validation record is set on the CNN (``joint_``), else none. Returns the check.
    """
    from models.learned.joint import JointDecision, joint_check

    check = joint_check(val_scores, val_kinds, val_units, args.threshold, args.seed)
    cnn.joint_ = (JointDecision().fit(val_scores, val_kinds) if check["best"] == "joint"
                  else None)
    return check


def tune_snr(text: str):
    """``--cnn-tune-snr``'s value: an SNR [dB] (``inf``: clean) or ``matched``."""
    if text == MATCHED:
        return MATCHED
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r}: accepted an SNR in dB (inf: clean) or 'matched'") from None


FIT_ON = ("train+val", "train")
"""``--baselines-fit-on``: what the baselines fit on, beside the test split."""


def fit_and_score(split: dict, on_validation: bool = False, fit_on: str = "train+val"
                  ) -> tuple[np.ndarray, np.ndarray]:
    """The records the baselines fit on and those every method is scored on.

    The test split, with the baselines fitted on training and validation (``fit_on``
    ``"train+val"``, schema 2.0's benchmark) or on training alone (``"train"``, the
    schema-2.1 benchmark's: the speeds the CNN trains on, so that in the split by
    operating condition no method fits at the validation speed); or, ``on_validation``,
    the validation split, fitted on training alone.
    """
    if fit_on not in FIT_ON:
        raise ValueError(f"fit_on = {fit_on!r}: accepted one of {FIT_ON}")
    if on_validation or fit_on == "train":
        return split["train"], split["val"] if on_validation else split["test"]
    return np.concatenate([split["train"], split["val"]]), split["test"]


def save_predictions(path: Path, predictions: dict) -> None:
    """``predictions`` into ``path`` whole or not at all (written aside, then renamed)."""
    part = path.with_name(path.stem + ".part.npz")
    np.savez_compressed(part, **predictions)
    part.replace(path)


def run_split(data, train, test, args, snrs, label, checkpoints=(), val=None, powers=None,
              on_row=None, predictions=None, done=None):
    """Rows of every method on one split; ``checkpoints``: the CNN's (several: an
    ensemble); ``val``: the validation ids of their run, on which ``--cnn-tune-snr``
    re-tunes the CNN's thresholds (``matched``: again at each scored SNR) and its
    temperature is fitted, both on one reading of them at each SNR;
    ``powers``: every record's noise power (``--noise-on healthy``), None: each
    record's own. With ``--baselines-fit matched`` the baselines are fitted again at
    each SNR, on the fit records with noise of another stream than the test's.
    ``on_row``: called with each row as it is scored (the run's results so far are
    then on disk should it stop). ``predictions``: a dict that receives, per method and
    SNR, its scores and decisions on the test records (``predictions.npz``), the record
    ids once under ``"<label>/record"``. At each SNR the CNN's row carries McNemar's
    exact test (:func:`models.metrics.mcnemar_exact`) of its exact match per record
    against the strongest other method's there (``"paired"``). ``done``: rows a stopped
    run scored already, keyed (split, method, SNR) (``--resume``), kept as they are, their
    decisions read from ``predictions``."""
    rows = []
    right = {}  # (method, snr) -> each test record exactly right
    done = done or {}

    def resumed(name, snr) -> bool:  # the row kept from the stopped run, if it scored it
        names = [name, "cnn_adapted"] if name == "cnn" and adapt else [name]
        if not all((label, n, float(snr)) in done for n in names):
            return False
        if not np.array_equal(predictions[f"{label}/record"], data["index"][test]):
            raise ValueError(f"--resume: the {label} split's test records differ from the "
                             "stopped run's")
        for n in names:
            row = done[label, n, float(snr)]
            right[n, snr] = np.all(predictions[f"{label}/{n}/{snr:g}/kinds"]
                                   == np.asarray(data["kinds"][test], bool), axis=1)
            rows.append(row)
            if on_row is not None:
                on_row(row)
        print(f"  {label:9s} {name:9s} SNR {snr:>5}: kept from the stopped run", flush=True)
        return True

    def power(ids):
        return None if powers is None else powers[ids]

    fit_records = Records.from_arrays(data, train)
    fit_labels = {"kinds": data["kinds"][train], "contributions": data["contributions"][train]}
    tune_on = val if checkpoints and args.cnn_tune_snr is not None else None
    tune_matched = args.cnn_tune_snr == MATCHED
    tuned_on = ("fit" if not checkpoints else "train.py (validation crops)" if tune_on is None
                else "validation at each row's SNR, read as scored" if tune_matched
                else f"validation at {args.cnn_tune_snr} dB, read as scored")
    chosen = methods(data["base_case"], args, checkpoints, "references" in data,
                     data.get("orders"), data.get("trees_orders", ()))
    held_out = val is not None and len(val) and args.baselines_fit_on == "train" \
        and not args.on_validation  # validation records no baseline is fitted on

    validation_scores = {}  # SNR -> the CNN's presence scores of the validation records
    adapt = bool(checkpoints) and getattr(args, "cnn_adapt_healthy", False) \
        and label == "operating" \
        and val is not None and len(val) > 0 and not args.on_validation

    def scores_of_validation(cnn, snr):
        """The CNN's scores of the validation records with noise at ``snr`` (a stream
        other than the test's), read as scored: computed once at each SNR, for both the
        thresholds and the temperature."""
        if snr not in validation_scores:
            records = noisy(Records.from_arrays(data, val, runs=runs_of(cnn)), snr,
                            args.seed + 2, val, power(val))
            validation_scores[snr] = cnn.record_outputs(records)[0]
        return validation_scores[snr]

    def tune(cnn, snr):  # as cnn.tune_thresholds does, on scores_of_validation
        from models.learned.training import tuned_thresholds

        cnn.thresholds_ = tuned_thresholds(scores_of_validation(cnn, snr),
                                           data["kinds"][tune_on], args.threshold)
        print(f"  {label:9s} cnn thresholds re-tuned on {len(tune_on)} validation records "
              f"at {snr} dB: " + " ".join(f"{t:.3f}" for t in cnn.thresholds_), flush=True)

    for name, method in chosen.items():
        matched = name != "cnn" and args.baselines_fit == "matched"
        tuned_at = None
        tuning = None
        todo = [snr for snr in snrs if not resumed(name, snr)]
        if not todo:
            continue
        if name in ("trees", "spectrum_trees") and args.trees_tune is not None:
            kept = [done[label, name, float(s)].get("tuning") for s in snrs
                    if (label, name, float(s)) in done]
            if kept and kept[0]:  # chosen before the stop: the same choice, not made again
                tuning = kept[0]
                method.best_params_ = dict(tuning["chosen"])
                for key, value in tuning["chosen"].items():
                    setattr(method, key, value)
            else:
                tuning = tune_trees(method, data, train, val, args.trees_tune, args, power,
                                    label)
        if not (name == "cnn" and checkpoints) and not matched:
            method.fit(fit_records, fit_labels)
        for snr in todo:
            if name == "cnn" and tune_on is not None:
                wanted = snr if tune_matched else args.cnn_tune_snr
                if wanted != tuned_at:
                    tune(method, wanted)
                    tuned_at = wanted
            if matched:  # as a classical alarm is set on its own sensor's records
                method.fit(noisy(fit_records, snr, args.seed + 3, train, power(train)),
                           fit_labels)
            joint = None
            if name == "cnn" and args.cnn_joint:
                joint = decide_jointly(method, scores_of_validation(method, snr),
                                       data["kinds"][val], data["unit"][val] if "unit" in data
                                       else np.asarray(val), args)
            records = noisy(Records.from_arrays(data, test, runs=runs_of(method)), snr,
                            args.seed + 1, test, power(test))
            start = time.perf_counter()
            diagnosis = method.predict(records)
            seconds = (time.perf_counter() - start) / max(len(test), 1)
            scores = evaluate(diagnosis, data["kinds"][test], data["contributions"][test],
                              interaction=(data["interaction"][test]
                                           if "interaction" in data else None))
            right[name, snr] = np.all(np.asarray(diagnosis.kinds, bool)
                                      == np.asarray(data["kinds"][test], bool), axis=1)
            if predictions is not None:
                predictions[f"{label}/record"] = np.asarray(data["index"][test])
                # the truth beside, so that runs joined later can be paired record by record
                predictions[f"{label}/truth"] = np.asarray(data["kinds"][test], bool)
                key = f"{label}/{name}/{snr:g}"
                predictions[f"{key}/scores"] = np.asarray(diagnosis.scores, np.float32)
                predictions[f"{key}/kinds"] = np.asarray(diagnosis.kinds, bool)
            calibration = check = None
            if name != "cnn" and held_out and args.baselines_threshold_check:
                check = threshold_check(
                    method.predict(noisy(Records.from_arrays(data, val), snr, args.seed + 2,
                                         val, power(val))).scores,
                    data["kinds"][val], data["unit"][val] if "unit" in data else np.asarray(val),
                    args.seed)
            if name == "cnn" and checkpoints and val is not None and len(val) >= 2:
                if not args.on_validation:
                    calibration = calibrated(scores_of_validation(method, snr), data, val,
                                             test, diagnosis, snr, args, label)
                # the criterion, confirmed on validation alone: with --on-validation, the
                # held-out exact match a recipe's choices are made on
                units = data["unit"][val] if "unit" in data else np.asarray(val)
                check = threshold_check(scores_of_validation(method, snr),
                                        data["kinds"][val], units, args.seed)
            rows.append({"split": label, "method": name, "snr_db": snr,
                         "noise_on": args.noise_on,
                         "fit_snr_db": (None if name == "cnn" and checkpoints
                                        else snr if matched else math.inf),
                         "threshold": threshold_criterion(name, checkpoints, tune_on, args),
                         "exact_match": scores["exact_match"], "macro_f1": scores["macro_f1"],
                         "contribution_mae": scores["contribution_mae"],
                         "contribution_mae_right": scores["contribution_mae_right"],
                         "contribution_mae_wrong": scores["contribution_mae_wrong"],
                         "contribution_mae_compound": scores["contribution_mae_compound"],
                         "by_interaction": scores.get("by_interaction"),
                         "by_compound": scores["by_compound"],
                         "seconds_per_record": seconds, "n_test": int(len(test)),
                         "scored_on": "validation" if args.on_validation else "test",
                         "thresholds": ([float(t) for t in method.thresholds_]
                                        if name == "cnn" else None),
                         "thresholds_tuned_on": tuned_on if name == "cnn" else None,
                         "thresholds_tuned_snr_db": tuned_at if name == "cnn" else None,
                         "cnn_networks": max(len(checkpoints), 1) if name == "cnn" else None,
                         "calibration": calibration,
                         "threshold_check": check,
                         "joint_check": joint,
                         "tuning": tuning,
                         "per_kind": scores["per_kind"]})
            if on_row is not None:
                on_row(rows[-1])
            print(f"  {label:9s} {name:9s} SNR {snr:>5}: exact {scores['exact_match']:.3f} "
                  f"macro-F1 {scores['macro_f1']:.3f} MAE {scores['contribution_mae']:.3f} "
                  f"{seconds * 1e3:.1f} ms/record", flush=True)
            if name == "cnn" and adapt:
                rows.append(adapted_row(method, rows[-1], records, data, val,
                                        scores_of_validation(method, snr), test, snr, args,
                                        label, power, right, predictions))
                if on_row is not None:
                    on_row(rows[-1])
        if name == "cnn":
            method.joint_ = None  # the next split's CNN decides by its thresholds again
    for row in rows:  # each CNN row against the strongest other method, record by record
        others = [r for r in rows if r["snr_db"] == row["snr_db"]
                  and r["method"] not in CNN_ROWS]
        if row["method"] not in CNN_ROWS or not others:
            continue
        best = max(others, key=lambda r: r["exact_match"])
        row["paired"] = {"against": best["method"], "test": "McNemar, exact",
                         **mcnemar_exact(right[row["method"], row["snr_db"]],
                                         right[best["method"], row["snr_db"]])}
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", required=True, nargs="+", help="dataset HDF5 file(s)")
    parser.add_argument("--out", default="outputs/benchmark")
    parser.add_argument("--cnn-checkpoint", default=None,
                        help="a train.py run's best.pt (split by record)")
    parser.add_argument("--cnn-ensemble-with", nargs="+", default=[], metavar="CHECKPOINT",
                        help="more best.pt of train.py runs on the same split as "
                             "--cnn-checkpoint (e.g. seed=2 data.split.seed=0): the CNN of "
                             "the record split is then their ensemble "
                             "(models.learned.cnn_ensemble)")
    parser.add_argument("--cnn-operating-checkpoint", default=None,
                        help="a train.py run's best.pt split by operating condition, for the "
                             "operating split (default: a CNN trained here)")
    parser.add_argument("--cnn-hop", type=int, default=None,
                        help="a checkpoint's CNN scores every window of its input length, "
                             "this many samples apart, over each whole record, and averages "
                             "them (default: the centre crop it was trained on)")
    parser.add_argument("--cnn-whole", action="store_true",
                        help="a checkpoint's CNN reads each whole record as one input (a "
                             "network that takes any length: a spectral branch with "
                             "spectrum_segment, e.g. model=wdcnn_welch)")
    parser.add_argument("--cnn-tune-snr", type=tune_snr, default=None,
                        help="re-tune a checkpoint's CNN per-kind thresholds on its run's "
                             "validation split read as the benchmark reads it (--cnn-whole, "
                             "--cnn-hop), with noise at this SNR [dB] (inf: clean), or "
                             "'matched': again at each scored SNR, as the baselines are "
                             "fitted; default: the thresholds train.py tuned on its "
                             "validation crops")
    parser.add_argument("--cnn-joint", action="store_true",
                        help="at each SNR, decide a checkpoint's CNN compound set jointly "
                             "from its six scores (models.learned.joint) where that beats "
                             "its per-kind thresholds on validation halves by unit "
                             "(joint_check in the row); fitted on the validation records "
                             "at that SNR, read as scored")
    parser.add_argument("--cnn-adapt-healthy", action="store_true",
                        help="on the split by operating condition, a row of its own "
                             "(cnn_adapted): the checkpoint's validation thresholds and "
                             "temperature carried to the test condition by the units' "
                             "healthy runs there (pairs of stored references; "
                             "models.learned.adaptation), no fault label read there")
    parser.add_argument("--methods", nargs="+",
                        choices=("cnn", "coherence", "envelope", "trees", "spectrum_trees"),
                        default=["cnn", "coherence", "envelope"],
                        help="the diagnosers; trees: gradient-boosted trees on the families' "
                             "line levels (models.classical.trees), with each record's healthy "
                             "reference where the file holds references; spectrum_trees: the "
                             "same trees on the order spectrum the schema-2.1 CNN reads "
                             "(models.classical.spectrum_trees)")
    parser.add_argument("--on-validation", action="store_true",
                        help="score on the checkpoints' runs' validation splits instead of "
                             "their test splits (fitting the baselines on the training "
                             "splits): to choose --cnn-hop or --cnn-whole without the test "
                             "split")
    parser.add_argument("--contribution-label", choices=("energy", "coherence"),
                        default="energy",
                        help="the contribution label fitted and scored: each fault's energy "
                             "share (schema 2's) or the seed paper's coherence share (schema "
                             "1's, the figures of record's)")
    parser.add_argument("--noise-on", choices=NOISE_ON_BENCHMARK, default="record",
                        help="what each SNR is set on: each record's own IAS fluctuation "
                             "power (default), the healthy gearbox's at the record's "
                             "condition, simulated from the file's config, or the record's "
                             "own healthy reference's (schema 2; both a sensor's floor), or "
                             "that true reference's power above --noise-cut-factor times the "
                             "speed loop's bandwidth (vibration: the gearbox's own, the "
                             "schema-2.1 benchmark's axis)")
    parser.add_argument("--noise-cut-factor", type=float, default=None,
                        help="--noise-on vibration: the cut, times the file's "
                             "gearbox.speed_control_bandwidth (>= 1; default 4)")
    parser.add_argument("--baselines-fit", choices=BASELINES_FIT, default="matched",
                        help="what the coherence and envelope baselines learn their "
                             "thresholds (and the envelope its logistic models) on: the fit "
                             "records with noise at each SNR they are then scored at "
                             "(matched, the default: the CNN learns its noise in training, "
                             "and a classical alarm is set on its own sensor's records), or "
                             "the clean fit records once (clean: the figures before "
                             "2026-12-17)")
    parser.add_argument("--threshold", choices=THRESHOLD_CRITERIA, default="f1",
                        help="what each kind's presence threshold maximises where this "
                             "command sets it (the baselines' fits, --cnn-tune-snr): f1 "
                             "(default) or accuracy, the share of records right on that "
                             "kind, which serves the exact match where a kind is read "
                             "poorly (models.base.best_threshold)")
    parser.add_argument("--snr", nargs="+", type=float,
                        default=[math.inf, 10.0, 0.0, -5.0])
    parser.add_argument("--fractions", nargs=3, type=float, default=[0.7, 0.0, 0.3],
                        help="train, val, test (by record); with --cnn-checkpoint the "
                             "splits of its training run are used instead")
    parser.add_argument("--window", type=int, default=2048)
    parser.add_argument("--epochs", type=int, default=30)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--baselines-fit-on", choices=FIT_ON, default="train+val",
                        help="what the baselines fit on: training and validation (schema "
                             "2.0's benchmark), or training alone (the schema-2.1 "
                             "benchmark's: the CNN's training speeds in the split by "
                             "operating condition)")
    parser.add_argument("--folds", type=int, default=None,
                        help="--split-by unit: deal the units into this many folds of test "
                             "units (every unit tested once, over the folds)")
    parser.add_argument("--fold", type=int, default=0,
                        help="with --folds: the fold tested (0 <= fold < folds)")
    parser.add_argument("--resume", action="store_true",
                        help="go on with the run stopped midway in --out, given the same "
                             "options: its rows are kept and only the others scored "
                             "(benchmarks/support/resume.py)")
    parser.add_argument("--no-operating-split", action="store_true")
    parser.add_argument("--operating-split-only", action="store_true",
                        help="score the split by operating condition alone (its methods "
                             "run apart from the first split's; merge_results.py joins them)")
    add_baseline_arguments(parser)
    parser.add_argument("--baselines-threshold-check", action="store_true",
                        help="confirm the threshold criterion on each baseline's validation "
                             "scores too, as on the CNN's (needs --baselines-fit-on train)")
    parser.add_argument("--measured", action="store_true",
                        help="every method reads the IAS each record's unit's encoder "
                             "measures (schema-2 files made with dataset.encoder), as "
                             "train.py data.measured=true serves it, instead of the true "
                             "IAS (kept in <data>.measured/ for the next run)")
    parser.add_argument("--split-by", choices=("record", "unit"), default="record",
                        help="the first split: by record, or by unit (each unit's records "
                             "on one side: schema-2 files; a --cnn-checkpoint's run must "
                             "have split the same way)")
    args = parser.parse_args(argv)
    if len(args.data) != 1:
        parser.error("--data: one file (concatenate datasets by generating them together)")
    if args.cnn_hop is not None and (args.cnn_hop < 1 or not (args.cnn_checkpoint
                                                              or args.cnn_operating_checkpoint)):
        parser.error(f"--cnn-hop {args.cnn_hop}: accepted an integer >= 1 [samples], with "
                     "--cnn-checkpoint or --cnn-operating-checkpoint")
    if args.operating_split_only and (args.no_operating_split or args.cnn_checkpoint):
        parser.error("--operating-split-only: accepted without --no-operating-split and "
                     "--cnn-checkpoint (the first split's)")
    checkpoints = [c for c in (args.cnn_checkpoint, args.cnn_operating_checkpoint) if c]
    if args.on_validation and not checkpoints:
        parser.error("--on-validation: accepted with --cnn-checkpoint or "
                     "--cnn-operating-checkpoint (the validation split of their runs)")
    if args.cnn_whole and (args.cnn_hop is not None or not checkpoints):
        parser.error("--cnn-whole: accepted with --cnn-checkpoint or "
                     "--cnn-operating-checkpoint, and without --cnn-hop")
    if args.cnn_tune_snr is not None and (args.on_validation or not checkpoints):
        parser.error("--cnn-tune-snr: accepted with --cnn-checkpoint or "
                     "--cnn-operating-checkpoint, and without --on-validation (it tunes on "
                     "the validation split, which must not then score it)")
    if args.cnn_adapt_healthy and (args.on_validation or not args.cnn_operating_checkpoint
                                   or args.no_operating_split):
        parser.error("--cnn-adapt-healthy: accepted with --cnn-operating-checkpoint and the "
                     "operating split, without --on-validation")
    if args.cnn_joint and not checkpoints:
        # with --on-validation its rows score the records it is fitted on: the figure to
        # read there is the row's joint_check, fitted and scored on halves by unit
        parser.error("--cnn-joint: accepted with --cnn-checkpoint or "
                     "--cnn-operating-checkpoint")
    if baseline_argument_error(args):
        parser.error(baseline_argument_error(args))
    if (args.trees_tune is not None or args.baselines_threshold_check) \
            and args.baselines_fit_on != "train":
        parser.error("--trees-tune and --baselines-threshold-check: accepted with "
                     "--baselines-fit-on train (the validation records must be no fit's)")
    if args.cnn_ensemble_with and not args.cnn_checkpoint:
        parser.error("--cnn-ensemble-with: accepted with --cnn-checkpoint")
    checkpoints += args.cnn_ensemble_with
    try:  # every check before any work
        split, by_op = (checkpoint_splits(ckpt, args.data[0], by) if ckpt else None
                        for ckpt, by in ((args.cnn_checkpoint, args.split_by),
                                         (args.cnn_operating_checkpoint, "operating")))
        for ckpt in args.cnn_ensemble_with:
            other = checkpoint_splits(ckpt, args.data[0], args.split_by)
            if any(not np.array_equal(other[k], split[k]) for k in split):
                raise ValueError(f"--cnn-ensemble-with {ckpt}: its run split the records "
                                 "otherwise than --cnn-checkpoint's; accepted runs on the same "
                                 "split (train.py data.split.seed=...)")
        if args.cnn_whole:
            for ckpt in checkpoints:
                takes_any_length(ckpt)
    except ValueError as err:
        parser.error(str(err))
    try:  # the file whole and finite, before any work: one line, no usage
        check_dataset_file(args.data[0])
    except (DatasetFileError, FileNotFoundError) as err:
        print(f"diagnosis: error: --data {err}", file=sys.stderr)
        return 2
    import h5py

    with h5py.File(args.data[0], "r") as f:
        has_references = "references" in f
    if args.noise_cut_factor is not None and args.noise_on != "vibration":
        print("diagnosis: error: --noise-cut-factor: accepted with --noise-on vibration only",
              file=sys.stderr)
        return 2
    if args.cnn_adapt_healthy and not has_references:
        print(f"diagnosis: error: --cnn-adapt-healthy: {args.data[0]} holds no references "
              "(the units' healthy runs it reads): accepted a schema-2 file with references",
              file=sys.stderr)
        return 2
    if args.noise_on in ("reference", "vibration") and not has_references:
        print(f"diagnosis: error: --noise-on {args.noise_on}: {args.data[0]} holds no references "
              "(accepted a schema-2 file made with dataset.reference=true)", file=sys.stderr)
        return 2
    if has_references:  # a benchmark never hands a method its test record as reference
        from datasets.splits import refuse_self_referencing_file

        try:
            refuse_self_referencing_file(args.data[0])
        except ValueError as err:
            print(f"diagnosis: error: --data {err}", file=sys.stderr)
            return 2
    # the split before any work: a bad --folds is refused before the file is read
    frac = tuple(args.fractions)
    if split is None:
        try:
            split = split_records(args.data[0], frac, seed=args.seed, by=args.split_by,
                                  **({} if args.folds is None else
                                     {"folds": args.folds, "fold": args.fold}))
        except ValueError as err:
            print(f"diagnosis: error: --folds: {err}", file=sys.stderr)
            return 2
    else:
        print(f"splits of the CNN's training run ({Path(args.cnn_checkpoint).parent.parent})")
    data = load_arrays(args.data[0], references=has_references)
    vibration = None
    if args.noise_on == "vibration":  # on the true references, before any measurement
        from datasets.features import vibration_power
        from datasets.noise_floor import NOISE_CUT_FACTOR, noise_cut_hz

        try:
            cut = noise_cut_hz(args.data[0], NOISE_CUT_FACTOR if args.noise_cut_factor is None
                               else args.noise_cut_factor)
        except ValueError as err:
            text = str(err)
            where = ("--noise-cut-factor" + text[len("noise_cut_factor"):]
                     if text.startswith("noise_cut_factor") else f"--noise-on vibration: {text}")
            print(f"diagnosis: error: {where}", file=sys.stderr)
            return 2
        vibration = vibration_power(data["references"], data["fs"], cut)
        print(f"noise set on each true reference's power above {cut:g} Hz")
    try:
        read_orders(data, args.data[0], args)
    except ValueError as err:
        print(f"diagnosis: error: {err}", file=sys.stderr)
        return 2
    if args.measured:
        try:
            source = measure_through_encoder(data, args.data[0])
        except ValueError as err:
            print(f"diagnosis: error: --measured: {err}", file=sys.stderr)
            return 2
        print(f"every record measured through its unit's encoder ({args.data[0]}): {source}")
    if args.contribution_label == "coherence":
        data["contributions"] = data["contributions_coherence"]
    powers = (NoiseFloor.of_file(args.data[0]).at(data["operating"])
              if args.noise_on == "healthy" else
              fluctuation_power(data["references"]) if args.noise_on == "reference" else
              vibration)
    out = Path(args.out)
    done, predictions = {}, {}  # predictions: every method's decisions on the test records
    if args.resume:
        from benchmarks.support.resume import scored_so_far

        try:
            done, predictions = scored_so_far(out, args)
        except ValueError as err:
            print(f"diagnosis: error: {err}", file=sys.stderr)
            return 2
        print(f"resuming {out}: {len(done)} rows kept")
    out.mkdir(parents=True, exist_ok=True)
    if not args.resume:
        from benchmarks.support.resume import write_options

        write_options(out, args)
    rows = []
    sources = {"operating": provenance([args.cnn_operating_checkpoint]
                                       if args.cnn_operating_checkpoint else []),
               "first": provenance([args.cnn_checkpoint, *args.cnn_ensemble_with]
                                   if args.cnn_checkpoint else [])}

    def keep(row):  # the rows so far on disk: a run stopped midway keeps what it scored
        source = sources["operating" if row["split"] == "operating" else "first"]
        row.setdefault(  # a row kept by --resume keeps the provenance it was scored with
            "provenance", source if row["method"] in CNN_ROWS else {**source, "checkpoints": {}})
        rows.append(row)
        (out / "results.json").write_text(json.dumps(rows, indent=1, default=str))
        save_predictions(out / "predictions.npz", predictions)

    if (args.cnn_checkpoint or not args.on_validation) and not args.operating_split_only:
        train, test = fit_and_score(split, args.on_validation, args.baselines_fit_on)
        print(f"{len(data['index'])} records: {len(train)} train, {len(test)} "
              f"{'validation' if args.on_validation else 'test'}")
        record_cnn = [args.cnn_checkpoint, *args.cnn_ensemble_with] if args.cnn_checkpoint \
            else []
        run_split(data, train, test, args, args.snr, args.split_by, record_cnn, split["val"],
                  powers, on_row=keep, predictions=predictions, done=done)
    if not args.no_operating_split and (args.cnn_operating_checkpoint
                                        or not args.on_validation):
        if by_op is None:
            by_op = split_records(args.data[0], frac, seed=args.seed, by="operating")
        train, test = fit_and_score(by_op, args.on_validation, args.baselines_fit_on)
        if len(test):
            operating_cnn = [args.cnn_operating_checkpoint] if args.cnn_operating_checkpoint \
                else []
            run_split(data, train, test, args, args.snr, "operating", operating_cnn,
                      by_op["val"], powers, on_row=keep, predictions=predictions, done=done)
    text = table(rows)
    (out / "results.md").write_text(text + "\n")
    (out / "results.json").write_text(json.dumps(rows, indent=1, default=str))
    save_predictions(out / "predictions.npz", predictions)
    figure(rows, out / "accuracy_vs_snr.png")
    print("\n" + text)
    print(f"\ntable: {out / 'results.md'}, {out / 'results.json'}; "
          f"figure: {out / 'accuracy_vs_snr.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
