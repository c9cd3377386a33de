"""The candidates for the network's recipe of record, trained and read on validation (issue 39).

``python benchmarks/recipe_run.py [--lanes 2] [--dry-run] [--only PATTERN]``

The rule is docs/TRAINING.md's "Choosing the recipe of record": each candidate is the
schema-2.1 benchmark's reference recipe (``experiment=benchmark_schema2_1``, its fold-0
run made by ``benchmarks/schema2_1_run.py``) with one change, trained on fold 0's
training units and read on its validation units alone (``diagnosis.py --on-validation``);
``recipe_choice.py`` sets them side by side. Beside them: the reference's second seed
(the initialisation's gap, and the two-network ensemble), its joint decisions, the
speed-invariant levels on the split by operating condition (read at its validation
speed), and the learning curve. Steps, resumption and lanes as in
``benchmarks/support/steps.py``; ``--with-benchmark`` runs the benchmark's own steps on the
same lanes (one machine, one queue). On a fresh machine, ``benchmarks/carry_runs.py
restore`` first puts back the steps another machine finished and kept.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.schema2_1_run import BY_UNIT, PATIENCE, READING  # noqa: E402
from benchmarks.support.steps import Step, main_of  # noqa: E402
from benchmarks.v3_run import MORE, OVERLAY, more_steps  # noqa: E402

REFERENCE = Path("outputs/benchmark_schema2_1")
"""Where benchmarks/schema2_1_run.py trains the reference recipe."""

#: Each candidate: its name and its one change to the reference recipe on fold 0.
CANDIDATES = {
    "reference_seed1": ["seed=1", "data.split.seed=0"],
    "paired": ["data.reference_channel=true"],
    "plateau": ["optimizer.scheduler=plateau",
                "+optimizer.plateau={factor:0.5,patience:3,min_lr:1.0e-5}",
                # the reference's backstop kept (12 epochs without a better validation
                # loss): set after its run had gone 10 epochs past its best, at epoch 8,
                # the loss rising while the rate fell (docs/TRAINING.md)
                "trainer.max_epochs=120", "trainer.patience=12"],
    "val_snrs": ["data.val_snr_db=[null,10.0,0.0,-5.0,-10.0,-20.0]"],
    "averaged": ["+data.reference_runs=3"],
    # added after the reference's own validation curve (fold 0): its validation loss is
    # lowest at epoch 8 of 20 and rises while the training loss keeps falling
    "dropout": ["model.net.dropout=0.5"],
    "weight_decay": ["optimizer.weight_decay=0.05"],
}
#: Candidates already measured and recorded in docs/TRAINING.md ("Measured so far"), with
#: the readings that need them (the ensemble, the joint decisions): left out of the queue
#: unless ``--all-candidates``, since a machine that lost their outputs would spend some
#: 5 h of 2 cores making the same figures again. The learning curve stays (its figure was
#: lost with them, and its parts cost about two trainings).
MEASURED = ("reference_seed1", "paired", "plateau", "val_snrs", "averaged")
#: The speed-invariant levels, on the split by operating condition.
INVARIANT = ["data.scalars=[log_rms_re_reference,load_torque]"]


def plan(root: Path, data: Path, python: str = sys.executable,
         with_benchmark: bool = False, more_records: bool = False,
         all_candidates: bool = False) -> list[Step]:
    """The candidates' steps; ``with_benchmark``: the benchmark's too, on the same lanes
    (once the recipe of record's overlay is written, ``benchmarks/v3_run.py``'s run of
    record; before, the schema-2.1 run's): its fold-0 training and scoring first (the
    candidates' reference), then the candidates, its other trainings and CNN scorings,
    and last the baselines' long scorings, what joins them and the encoder axis.
    ``more_records``: the candidate trained on 10,000 more records too (:data:`MORE`),
    their generation on one lane right after the learning curve that called for them (or,
    the curve measured, after the other candidates' trainings). ``all_candidates``: the
    :data:`MEASURED` ones too."""
    steps = candidate_steps(root, data, python, more_records, all_candidates)
    if not with_benchmark:
        return steps
    if OVERLAY.is_file():
        from benchmarks.v3_run import plan as record_plan

        benchmark = record_plan(Path("outputs/benchmark_v3"), data, python)
    else:
        from benchmarks.schema2_1_run import plan as schema2_1_plan

        benchmark = schema2_1_plan(REFERENCE, data, python)
    names = {s.name for s in steps}  # the records' steps, where both plans hold them
    benchmark = [s for s in benchmark if s.name not in names]
    # the reference's operating run too, ahead of the candidates: the speed-invariant
    # candidate is judged against it, and the choice names benchmark_v3_operating's recipe
    first = [s for s in benchmark
             if s.name in ("generate", "train_fold0", "cnn_fold0", "train_operating")]
    late = [s for s in benchmark if s.name.startswith(
        ("baselines_", "merge_", "spread", "encoder_axis", "record_"))]
    return first + steps + [s for s in benchmark if s not in first + late] + late


def candidate_steps(root: Path, data: Path, python: str = sys.executable,
                    more_records: bool = False, all_candidates: bool = False) -> list[Step]:
    candidates = {name: changes for name, changes in CANDIDATES.items()
                  if all_candidates or name not in MEASURED}

    def train(name, experiment, out, changes):
        own = any(c.startswith("trainer.patience=") for c in changes)
        # after the records: on a fresh machine they are generated first
        return Step(name, [python, "train.py", f"experiment={experiment}", *changes,
                           *(() if own else (PATIENCE,)),
                           "trainer.progress=false", f"hydra.run.dir={out}"],
                    out / "test_metrics.json", (data,), [f"trainer.resume={out}"],
                    out / "checkpoints" / "last.pt")

    def validate(name, out, after, *more):
        # each whole record, as the benchmark reads it; the thresholds of the figure are
        # the threshold check's, fitted on half the validation units (not --cnn-tune-snr,
        # which would tune on the records scored)
        return Step(name, [python, "benchmarks/diagnosis.py", "--data", str(data), *READING,
                           "--cnn-whole", "--methods", "cnn", "--on-validation", *more,
                           "--out", str(out)],
                    out / "results.md", after, ["--resume"], out / "args.json")

    def first_split(checkpoint, *more):
        return (*BY_UNIT, "--fold", "0", "--no-operating-split", "--cnn-checkpoint",
                str(checkpoint), *more)

    reference = REFERENCE / "train_fold0" / "checkpoints" / "best.pt"
    trained = REFERENCE / "train_fold0" / "test_metrics.json"  # its run finished
    operating = REFERENCE / "train_operating" / "test_metrics.json"
    steps = [train(f"train_{name}", "benchmark_schema2_1", root / name,
                   ["data.split.fold=0", *changes])
             for name, changes in candidates.items()]
    steps.append(train("train_operating_invariant", "benchmark_schema2_1_operating",
                       root / "operating_invariant", INVARIANT))
    generated = []
    if more_records:
        generated = more_steps(root, python)
        generated[0] = dataclasses.replace(generated[0], after=(data,))  # not beside it
        more = train("train_more", "benchmark_schema2_1", root / "more",
                     ["data.split.fold=0", f"+data.extra_train_paths=[{MORE}]"])
        more = dataclasses.replace(more, after=(data, "measure_more"))
        steps.insert(1 if all_candidates else len(candidates), more)
    val = root / "validation"
    steps.append(validate("val_reference", val / "reference", (trained,),
                          *first_split(reference)))
    steps += [validate(f"val_{name}", val / name, (f"train_{name}",),
                       *first_split(root / name / "checkpoints" / "best.pt"))
              for name in candidates]
    if all_candidates:
        steps += [
            validate("val_ensemble", val / "ensemble", ("train_reference_seed1", trained),
                     *first_split(reference, "--cnn-ensemble-with",
                                  str(root / "reference_seed1" / "checkpoints" / "best.pt"))),
            validate("val_joint", val / "joint", (trained,),
                     *first_split(reference, "--cnn-joint"))]
    steps += [
        validate("val_operating", val / "operating", (operating,), "--operating-split-only",
                 "--cnn-operating-checkpoint",
                 str(REFERENCE / "train_operating" / "checkpoints" / "best.pt")),
        validate("val_operating_invariant", val / "operating_invariant",
                 ("train_operating_invariant",), "--operating-split-only",
                 "--cnn-operating-checkpoint",
                 str(root / "operating_invariant" / "checkpoints" / "best.pt"))]
    if more_records:
        steps.append(validate("val_more", val / "more", ("train_more",),
                              *first_split(root / "more" / "checkpoints" / "best.pt")))
    names = ["reference", *candidates, *(["ensemble"] if all_candidates else []),
             *(["more"] if more_records else [])]
    steps += [
        Step("choice", [python, "benchmarks/recipe_choice.py", "--out", str(root / "choice"),
                        *(f"{n}={val / n / 'results.json'}" for n in names)],
             root / "choice" / "recipe_choice.md", tuple(f"val_{n}" for n in names)),
        Step("choice_operating", [python, "benchmarks/recipe_choice.py", "--out",
                                  str(root / "choice_operating"),
                                  *(f"{n}={val / n / 'results.json'}"
                                    for n in ("operating", "operating_invariant"))],
             root / "choice_operating" / "recipe_choice.md",
             ("val_operating", "val_operating_invariant"))]
    # each candidate's reading right after its training, so that figures come as the
    # lanes go (a lane takes the first step ready); the learning curve second (after the
    # second seed): whether more records would help decides whether more are generated,
    # which takes hours of its own
    curve = Step("learning_curve", [python, "benchmarks/learning_curve.py", "--out",
                                    str(root / "learning_curve"), "--records", "1000", "2000",
                                    "4000", "--units", "10", "20", "--all-run",
                                    str(REFERENCE / "train_fold0"),
                                    "experiment=benchmark_schema2_1", "data.split.fold=0",
                                    "trainer.progress=false"],
                 root / "learning_curve" / "learning_curve.json", (trained,))
    trainings = [s for s in steps if s.name.startswith("train_")]
    readings = [s for s in steps if s not in trainings]
    ordered, trained_names = [], set()
    for training in trainings:  # then each reading whose last named training this is
        ordered.append(training)
        trained_names.add(training.name)
        ordered += [s for s in readings if s not in ordered and training.name in s.after
                    and {a for a in s.after if isinstance(a, str)} <= trained_names]
    ordered += [s for s in readings if s not in ordered]
    if not all_candidates:  # the curve measured: the records after the other trainings,
        # the reference's reading first (what each candidate is judged against)
        ordered = [s for s in ordered if s.name == "val_reference"] + [
            s for s in ordered if s.name != "val_reference"]
        at = [s.name for s in ordered].index("train_more") if more_records else 0
        return ordered[:at] + [curve] + generated + ordered[at:]
    return ordered[:1] + [curve] + generated + ordered[1:]


def main(argv=None) -> int:
    return main_of(plan, __doc__, argv, root="outputs/v3", data="data/benchmark_schema2_1.h5",
                   flags={"with_benchmark": "run the schema-2.1 benchmark's steps too, on "
                          "the same lanes: trainings and CNN scorings first, the baselines' "
                          "scorings last",
                          "more_records": "the candidate trained on 10,000 more records of "
                          "other units too (docs/TRAINING.md's rule), generated first"})


if __name__ == "__main__":
    sys.exit(main())
