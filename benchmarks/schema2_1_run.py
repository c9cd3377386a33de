"""The schema-2.1 benchmark's whole run (``make bench-schema2-1``), resumable, on one or more lanes.

``python benchmarks/schema2_1_run.py [--lanes 2] [--dry-run] [--only PATTERN]``

The run of docs/benchmark/DEFINITION_2_1.md as its steps: the records; per fold, the
CNN's training, the baselines' scoring and the CNN's, apart, then joined
(``merge_results.py``); the same on the split by operating condition; the folds' mean
and spread (``seed_spread.py --over folds``); the encoder axis on fold 0. Each step
runs as its own process, its output in ``logs/<step>.log`` under the run's directory.

A step is done when the file it finishes with exists (a training's
``test_metrics.json``, a scoring's ``results.md``); run again, the command skips what is
done and resumes what was stopped midway: a training with ``trainer.resume``, a scoring
with ``--resume``. With ``--lanes N``, up to N steps run at once, each on one thread,
the first runnable step of the list taken first (the trainings, then the scorings that
wait on them). ``--dry-run`` prints the plan: each step, whether it is done, and the
command it would run.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.support.steps import Step, main_of  # noqa: E402

FOLDS = (0, 1, 2, 3, 4)
BASELINES = ("coherence", "envelope", "trees", "spectrum_trees")
#: How every method reads the records (the definition's noise axis, fit and thresholds).
READING = ("--measured", "--noise-on", "vibration", "--snr", "inf", "10", "0", "-5", "-10",
           "-20", "--threshold", "accuracy", "--baselines-fit-on", "train",
           "--baselines-threshold-check", "--envelope-reference", "--coherence-orders",
           "dataset", "--trees-orders", "dataset", "--trees-slip", "0.02", "--trees-scalars",
           "--trees-tune", "0")
#: How the CNN's checkpoint is read (each whole record, thresholds re-tuned at each SNR).
CNN_READING = ("--cnn-whole", "--cnn-tune-snr", "matched")
BY_UNIT = ("--split-by", "unit", "--fractions", "0.7", "0.1", "0.2", "--folds", "5")
#: How long a training looks past its best epoch (docs/TRAINING.md, "What a training
#: costs"): 6 epochs without a better validation loss, the recipe's 12 halved. In the
#: nine fold-0 runs finished by 2026-12-25 no improvement came more than 3 epochs after
#: the one before, so 6 stops each at the same best checkpoint, a third sooner.
PATIENCE = "trainer.patience=6"


def plan(root: Path, data: Path, python: str = sys.executable) -> list[Step]:
    """Every step of the run, in the order lanes take them. The baselines' scorings share
    one store of each record's readings (``--readings-store``): every split reads the
    same records at the same SNRs, so only the first to read a record computes it."""
    def train(name, experiment, out, *more):
        return Step(name, [python, "train.py", f"experiment={experiment}", *more, PATIENCE,
                           "trainer.progress=false", f"hydra.run.dir={out}"],
                    out / "test_metrics.json", ("generate",),
                    [f"trainer.resume={out}"], out / "checkpoints" / "last.pt")

    def score(name, out, after, *more):
        return Step(name, [python, "benchmarks/diagnosis.py", "--data", str(data),
                           *READING, *more, "--out", str(out)],
                    out / "results.md", after, ["--resume"], out / "args.json")

    def merge(name, out, *sources, after):
        return Step(name, [python, "benchmarks/merge_results.py", "--out", str(out),
                           *(str(s / "results.json") for s in sources)],
                    out / "results.md", after)

    steps = [Step("generate", [python, "-m", "datasets.generate", "dataset=benchmark_schema2_1",
                               "executor.progress=false", f"hydra.run.dir={root}/generate"],
                  data)]
    for k in FOLDS:
        run = root / f"train_fold{k}"
        steps += [
            train(f"train_fold{k}", "benchmark_schema2_1", run, f"data.split.fold={k}"),
            score(f"baselines_fold{k}", root / f"fold{k}_baselines", ("generate",),
                  "--methods", *BASELINES, *BY_UNIT, "--fold", str(k), "--no-operating-split",
                  "--readings-store", str(root / "readings")),
            score(f"cnn_fold{k}", root / f"fold{k}_cnn", (f"train_fold{k}",), *CNN_READING,
                  "--methods", "cnn", *BY_UNIT, "--fold", str(k), "--no-operating-split",
                  "--cnn-checkpoint", str(run / "checkpoints" / "best.pt")),
            merge(f"merge_fold{k}", root / f"fold{k}", root / f"fold{k}_cnn",
                  root / f"fold{k}_baselines",
                  after=(f"cnn_fold{k}", f"baselines_fold{k}"))]
    run = root / "train_operating"
    steps += [
        train("train_operating", "benchmark_schema2_1_operating", run),
        score("baselines_operating", root / "operating_baselines", ("generate",),
              "--methods", *BASELINES, "--operating-split-only",
              "--readings-store", str(root / "readings")),
        score("cnn_operating", root / "operating_cnn", ("train_operating",), *CNN_READING,
              "--methods", "cnn", "--operating-split-only", "--cnn-operating-checkpoint",
              str(run / "checkpoints" / "best.pt")),
        merge("merge_operating", root / "operating", root / "operating_cnn",
              root / "operating_baselines", after=("cnn_operating", "baselines_operating")),
        Step("spread", [python, "benchmarks/seed_spread.py", "--over", "folds", "--out",
                        str(root / "folds"),
                        *(str(root / f"fold{k}" / "results.json") for k in FOLDS),
                        str(root / "operating" / "results.json")],
             root / "folds" / "results.md",
             (*(f"merge_fold{k}" for k in FOLDS), "merge_operating")),
        Step("encoder_axis", [python, "benchmarks/encoder_axis.py", "--data", str(data),
                              "--folds", "5", "--fold", "0", "--fractions", "0.7", "0.1",
                              "0.2", "--threshold", "accuracy", "--methods", "cnn", "trees",
                              "--cnn-checkpoint",
                              str(root / "train_fold0" / "checkpoints" / "best.pt"),
                              "--out", str(root / "encoder_axis")],
             root / "encoder_axis" / "results.md", ("train_fold0",))]
    return steps


def main(argv=None) -> int:
    return main_of(plan, __doc__, argv, root="outputs/benchmark_schema2_1",
                   data="data/benchmark_schema2_1.h5")


if __name__ == "__main__":
    sys.exit(main())
