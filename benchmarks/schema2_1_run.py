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

import argparse
import fnmatch
import os
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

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


@dataclass
class Step:
    """One process of the run: its command, the file it ends with, what it waits on."""

    name: str
    command: list[str]
    done: Path
    after: tuple[str, ...] = ()
    resume: list[str] = field(default_factory=list)
    """Arguments added when the step was stopped midway."""
    partial: Path | None = None
    """A file that exists once the step has started (then it resumes)."""

    def is_done(self) -> bool:
        return self.done.is_file()

    def to_run(self) -> list[str]:
        started = self.partial is not None and self.partial.exists()
        return self.command + (self.resume if started else [])


def plan(root: Path, data: Path, python: str = sys.executable) -> list[Step]:
    """Every step of the run, in the order lanes take them."""
    def train(name, experiment, out, *more):
        return Step(name, [python, "train.py", f"experiment={experiment}", *more,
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
                  "--methods", *BASELINES, *BY_UNIT, "--fold", str(k), "--no-operating-split"),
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
              "--methods", *BASELINES, "--operating-split-only"),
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


def run(steps: list[Step], lanes: int, root: Path, poll_s: float = 5.0,
        waits_on: dict | None = None) -> int:
    """Run the steps not done, up to ``lanes`` at once; 0 once every step is done, 1 on a
    step that failed (the others running are let finish, none new started).
    ``waits_on``: every step by name, the ones not run here included (default: these)."""
    logs = root / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ)
    if lanes > 1:  # one core each
        env.update(OMP_NUM_THREADS="1", MKL_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    by_name = waits_on or {s.name: s for s in steps}
    running: dict[str, tuple[subprocess.Popen, float]] = {}
    failed = []
    start = time.perf_counter()
    try:
        while True:
            for name, (proc, began) in list(running.items()):
                if proc.poll() is None:
                    continue
                del running[name]
                ok = proc.returncode == 0 and by_name[name].is_done()
                print(f"[{(time.perf_counter() - start) / 3600:5.2f} h] {name} "
                      f"{'done' if ok else f'FAILED (exit {proc.returncode})'} after "
                      f"{(time.perf_counter() - began) / 3600:.2f} h", flush=True)
                if not ok:
                    failed.append(name)
            todo = [s for s in steps if not s.is_done()]
            if not todo and not running:
                print(f"every step done ({len(steps)})", flush=True)
                return 0
            if failed and not running:
                print(f"stopped: {', '.join(failed)} failed (see {logs})", file=sys.stderr)
                return 1
            while not failed and len(running) < lanes:
                ready = [s for s in todo if s.name not in running
                         and all(by_name[a].is_done() for a in s.after)]
                if not ready:
                    if not running:  # what they wait on is not run here and not done
                        print("stopped: " + ", ".join(
                            f"{s.name} waits on {[a for a in s.after if not by_name[a].is_done()]}"
                            for s in todo), file=sys.stderr)
                        return 1
                    break
                step = ready[0]
                command = step.to_run()
                if lanes > 1 and step.name.startswith("train"):
                    command = command + ["trainer.num_threads=1"]
                log = open(logs / f"{step.name}.log", "a")  # noqa: SIM115 - the child's
                print(f"[{(time.perf_counter() - start) / 3600:5.2f} h] {step.name} "
                      f"started ({len(todo)} steps left): {' '.join(command)}", flush=True)
                running[step.name] = (subprocess.Popen(command, stdout=log,
                                                       stderr=subprocess.STDOUT, env=env),
                                      time.perf_counter())
            time.sleep(poll_s)
    except KeyboardInterrupt:
        for proc, _ in running.values():
            proc.terminate()
        print("stopped; run the command again to resume", file=sys.stderr)
        return 130


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", default="outputs/benchmark_schema2_1",
                        help="the run's directory")
    parser.add_argument("--data", default="data/benchmark_schema2_1.h5")
    parser.add_argument("--lanes", type=int, default=1,
                        help="steps run at once (each on one thread when more than 1)")
    parser.add_argument("--only", nargs="+", metavar="PATTERN", default=None,
                        help="run only the steps whose names match (e.g. 'train_*' "
                             "'*fold0'); what they wait on must be done")
    parser.add_argument("--dry-run", action="store_true",
                        help="print each step, whether it is done, and its command")
    args = parser.parse_args(argv)
    if args.lanes < 1:
        parser.error(f"--lanes {args.lanes}: accepted an integer >= 1")
    root = Path(args.root)
    steps = plan(root, Path(args.data))
    every = {s.name: s for s in steps}
    if args.only:
        chosen = [s for s in steps if any(fnmatch.fnmatch(s.name, p) for p in args.only)]
        if not chosen:
            parser.error(f"--only {' '.join(args.only)}: no step matches; the steps are "
                         + ", ".join(s.name for s in steps))
        steps = chosen
    if args.dry_run:
        for s in steps:
            state = "done" if s.is_done() else ("resumes" if s.partial is not None
                                                and s.partial.exists() else "to run")
            print(f"{s.name:20s} {state:8s} {' '.join(s.to_run())}")
        return 0
    return run(steps, args.lanes, root, waits_on=every)


if __name__ == "__main__":
    sys.exit(main())
