"""Steps of a long run, each a process of its own, skipped when done, resumed when stopped.

:class:`Step` is one command, the file it ends with and the steps it waits on;
:func:`run_steps` runs those not done on a number of lanes, the first ready one of the list
taken first, each step's output in ``logs/<step>.log``; :func:`main_of` is the command
line a plan gets (``--lanes``, ``--only``, ``--dry-run``). Used by
``benchmarks/schema2_1_run.py`` and ``benchmarks/recipe_run.py``.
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


@dataclass
class Step:
    """One process of the run: its command, the file it ends with, what it waits on."""

    name: str
    command: list[str]
    done: Path
    after: tuple[str | Path, ...] = ()
    """The steps it waits on, by name, or files another run makes (a path: its existence)."""
    resume: list[str] = field(default_factory=list)
    """Arguments added when the step was stopped midway."""
    partial: Path | None = None
    """A file that exists once the step has started (then it resumes)."""

    def is_done(self) -> bool:
        return self.done.is_file()

    def to_run(self) -> list[str]:
        started = self.partial is not None and self.partial.exists()
        return self.command + (self.resume if started else [])



def run_steps(steps: list[Step], lanes: int, root: Path, poll_s: float = 5.0,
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

    def ready_for(a) -> bool:
        # a step still running is not done, even where its output is already written
        return a.is_file() if isinstance(a, Path) else (
            a not in running and by_name[a].is_done())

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
                         and all(ready_for(a) for a in s.after)]
                if not ready:
                    if not running:  # what they wait on is not run here and not done
                        print("stopped: " + ", ".join(
                            f"{s.name} waits on {[str(a) for a in s.after if not ready_for(a)]}"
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


def main_of(plan, doc: str, argv=None, root: str = "outputs", data: str | None = None,
            flags: dict | None = None) -> int:
    """The command line of a plan: ``plan(root, data, **flags)`` gives its steps;
    ``flags``: the plan's own switches, ``{name: help}`` (``--name-with-dashes``)."""
    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    for name, text in (flags or {}).items():
        parser.add_argument(f"--{name.replace('_', '-')}", action="store_true", help=text)
    parser.add_argument("--root", default=root, help="the run's directory")
    if data is not None:
        parser.add_argument("--data", default=data)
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
    root_dir = Path(args.root)
    switches = {name: getattr(args, name) for name in (flags or {})}
    steps = plan(root_dir, Path(args.data), **switches) if data is not None \
        else plan(root_dir, **switches)
    every = {s.name: s for s in steps}
    if args.only:
        steps = [s for s in steps if any(fnmatch.fnmatch(s.name, p) for p in args.only)]
        if not steps:
            parser.error(f"--only {' '.join(args.only)}: no step matches; the steps are "
                         + ", ".join(every))
    if args.dry_run:
        for s in steps:
            state = "done" if s.is_done() else ("resumes" if s.partial is not None
                                                and s.partial.exists() else "to run")
            print(f"{s.name:20s} {state:8s} {' '.join(s.to_run())}")
        return 0
    return run_steps(steps, args.lanes, root_dir, waits_on=every)
