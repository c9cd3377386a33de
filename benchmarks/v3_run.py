"""The benchmark of record (``make bench-diagnosis``), resumable, on one or more lanes.

``python benchmarks/v3_run.py [--lanes 2] [--dry-run] [--only PATTERN]``

The schema-2.1 definition (docs/benchmark/DEFINITION_2_1.md) run with the network's
recipe of record, ``experiment=benchmark_v3`` (docs/TRAINING.md, issue 39), beside the
definition's reference recipe and its baselines:

- the schema-2.1 run's steps (``benchmarks/schema2_1_run.py``: the records, the
  reference recipe's CNN and the four baselines on every fold and the split by operating
  condition), under ``outputs/benchmark_schema2_1/``;
- the records the recipe of record trains on besides, where its overlay names them
  (``data.extra_train_paths``: :data:`MORE`, generated and measured once);
- the recipe of record trained on every fold and on the split by operating condition
  (``outputs/benchmark_v3/``), each network published without its training state under
  ``docs/benchmark/v3/cnn_<split>/`` (``benchmarks/publish_run.py``) and scored from there,
  so that the rows' sha256 are the committed files';
- per split, one table of the three (``merge_results.py``: the recipe of record's
  ``cnn``, the reference recipe's as ``cnn_reference``, the baselines), each CNN row
  paired against the strongest baseline; above the training speeds, the label-free
  adaptation at the test speed beside it (``cnn_adapted``, a row apart from the
  record's); the folds' mean and spread
  (``seed_spread.py --over folds``); the encoder axis on fold 0 (the recipe of record
  and both tree baselines). These land in ``docs/benchmark/v3/``.

Steps, resumption and lanes as in ``benchmarks/support/steps.py``.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.schema2_1_run import BY_UNIT, CNN_READING, FOLDS, PATIENCE, READING  # noqa: E402
from benchmarks.schema2_1_run import plan as schema2_1_plan  # noqa: E402
from benchmarks.support.steps import Step, main_of  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = Path("outputs/benchmark_schema2_1")
"""The schema-2.1 run: the reference recipe's CNN and the baselines (``schema2_1_run.py``)."""
PUBLISHED = Path("docs/benchmark/v3")
"""What the run of record commits: its networks, tables and figures."""
OVERLAY = ROOT / "configs" / "experiment" / "benchmark_v3.yaml"
RECIPE, RECIPE_OPERATING = "benchmark_v3", "benchmark_v3_operating"
#: More records of another unit population (docs/TRAINING.md's "More records"): none of
#: them a validation or test unit of the benchmark's file.
MORE = Path("data/benchmark_schema2_1_more.h5")
MORE_DATASET = ("dataset=benchmark_schema2_1", "dataset.seed=2027",
                "dataset.name=benchmark_schema2_1_more")


def more_steps(root: Path, python: str = sys.executable) -> list[Step]:
    """:data:`MORE`'s generation (on one worker: the other lane trains meanwhile) and its
    measurement into the file's cache, once ahead, so that no training measures it."""
    measured = root / "generate_more" / "measured.json"
    return [Step("generate_more", [python, "-m", "datasets.generate", *MORE_DATASET,
                                   "executor.workers=1", "executor.progress=false",
                                   f"hydra.run.dir={root}/generate_more"], MORE),
            Step("measure_more", [python, "-m", "datasets.measured_store", str(MORE),
                                  "--summary", str(measured)], measured, ("generate_more",))]


def trains_on_more(overlay: Path | None = None) -> bool:
    """Whether the recipe of record trains on :data:`MORE` too (its overlay, by default
    :data:`OVERLAY`, says so)."""
    from omegaconf import OmegaConf

    data = OmegaConf.load(overlay or OVERLAY).get("data") or {}
    return str(MORE) in [str(p) for p in (data.get("extra_train_paths") or [])]


def record_steps(root: Path, data: Path, python: str = sys.executable,
                 published: Path = PUBLISHED, reference: Path = REFERENCE,
                 more: bool = False) -> list[Step]:
    """The recipe of record's steps, after the schema-2.1 run's they join."""
    before = ("generate", *(("measure_more",) if more else ()))

    def train(split, experiment, *changes):
        out = root / f"train_{split}"
        return Step(f"train_v3_{split}", [python, "train.py", f"experiment={experiment}",
                                          *changes, PATIENCE, "trainer.progress=false",
                                          f"hydra.run.dir={out}"],
                    out / "test_metrics.json", before, [f"trainer.resume={out}"],
                    out / "checkpoints" / "last.pt")

    def publish(split):
        dest = published / f"cnn_{split}"
        return Step(f"publish_v3_{split}", [python, "benchmarks/publish_run.py",
                                            str(root / f"train_{split}"), str(dest)],
                    dest / "checkpoints" / "best.pt", (f"train_v3_{split}",))

    def score(split, *more_args):
        out = root / f"{split}_cnn"
        checkpoint = published / f"cnn_{split}" / "checkpoints" / "best.pt"
        flag = "--cnn-operating-checkpoint" if split == "operating" else "--cnn-checkpoint"
        return Step(f"cnn_v3_{split}", [python, "benchmarks/diagnosis.py", "--data", str(data),
                                        *READING, *CNN_READING, "--methods", "cnn", *more_args,
                                        flag, str(checkpoint), "--out", str(out)],
                    out / "results.md", (f"publish_v3_{split}",), ["--resume"],
                    out / "args.json")

    def join(split, cnn_step, baselines_step):
        out = published / split
        return Step(f"record_{split}", [
            python, "benchmarks/merge_results.py", "--out", str(out),
            f"{root / f'{split}_cnn' / 'results.json'}:"
            + ("cnn,cnn_adapted" if split == "operating" else "cnn"),
            f"{reference / f'{split}_cnn' / 'results.json'}:cnn=cnn_reference",
            str(reference / f"{split}_baselines" / "results.json")],
            out / "results.md", (f"cnn_v3_{split}", cnn_step, baselines_step))

    trainings, joins = [], []
    for k in FOLDS:
        split = f"fold{k}"
        trainings += [train(split, RECIPE, f"data.split.fold={k}"), publish(split),
                      score(split, *BY_UNIT, "--fold", str(k), "--no-operating-split")]
        joins.append(join(split, f"cnn_fold{k}", f"baselines_fold{k}"))
    # above the training speeds, beside the record's row, the label-free adaptation a
    # user can make at a new speed (``cnn_adapted``: from the healthy runs there)
    trainings += [train("operating", RECIPE_OPERATING), publish("operating"),
                  score("operating", "--operating-split-only", "--cnn-adapt-healthy")]
    joins.append(join("operating", "cnn_operating", "baselines_operating"))
    joins += [
        Step("record_spread", [python, "benchmarks/seed_spread.py", "--over", "folds",
                               "--out", str(published / "folds"),
                               *(str(published / f"fold{k}" / "results.json") for k in FOLDS),
                               str(published / "operating" / "results.json")],
             published / "folds" / "results.md",
             (*(f"record_fold{k}" for k in FOLDS), "record_operating")),
        Step("record_encoder_axis", [
            python, "benchmarks/encoder_axis.py", "--data", str(data), "--folds", "5",
            "--fold", "0", "--fractions", "0.7", "0.1", "0.2", "--threshold", "accuracy",
            "--methods", "cnn", "trees", "spectrum_trees", "--cnn-checkpoint",
            str(published / "cnn_fold0" / "checkpoints" / "best.pt"),
            "--out", str(published / "encoder_axis")],
            published / "encoder_axis" / "results.md", ("publish_v3_fold0",))]
    return trainings + joins


def plan(root: Path, data: Path, python: str = sys.executable,
         published: Path = PUBLISHED, reference: Path = REFERENCE) -> list[Step]:
    """Every step, in the order lanes take them: the records, the recipe of record's
    trainings and scorings, the reference recipe's, then the baselines' long scorings and
    what joins them (the schema-2.1 run's own tables and encoder axis left out: the
    record's hold its rows)."""
    more = trains_on_more()
    base = [s for s in schema2_1_plan(reference, data, python)
            if not s.name.startswith(("merge_", "spread", "encoder_axis"))]
    first = [s for s in base if s.name == "generate"]
    baselines = [s for s in base if s.name.startswith("baselines_")]
    cnn = [s for s in base if s not in first + baselines]
    record = record_steps(root, data, python, published, reference, more)
    trainings = [s for s in record if not s.name.startswith("record_")]
    joins = [s for s in record if s not in trainings]
    return (first + (more_steps(root, python) if more else []) + trainings + cnn
            + baselines + joins)


def main(argv=None) -> int:
    return main_of(plan, __doc__, argv, root="outputs/benchmark_v3",
                   data="data/benchmark_schema2_1.h5")


if __name__ == "__main__":
    sys.exit(main())
