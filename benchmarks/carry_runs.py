"""The queue's finished steps kept in the repository, so that another machine resumes the
run where this one stopped: ``python benchmarks/carry_runs.py keep | restore [--dry-run]``.

The run of record and the candidates (``benchmarks/recipe_run.py --with-benchmark
--more-records``) write under ``outputs/``, which git ignores: the records, the networks'
training state, the encoder's measurement caches. A machine that is handed back loses
them, and the queue would start again from its first training. What a later step needs
of a finished one is small: a training's network and split, a scoring's rows and
per-record decisions.

- ``keep`` copies every finished step's folder under ``outputs/`` into
  :data:`KEPT` (the same path below it): its files up to :data:`MAX_BYTES` each, a
  training's ``checkpoints/best.pt`` without its training state
  (:func:`models.learned.checkpoint.publish_checkpoint`: the same network, a third of
  the size), no other checkpoint, no log. The records and their measurement are not kept
  (the generator makes the same records again from the config and seed).
- ``restore`` copies them back where ``outputs/`` lacks them; the queue then skips those
  steps (each step is done where its output is).

A kept training cannot be resumed (no training state) and needs not be: it finished. Rows
scored before a restore name the sha256 of the full checkpoint they read, rows scored
after it that of its stripped copy (the same weights).
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

OUTPUTS = Path("outputs")
KEPT = Path("docs/benchmark/v3/steps")
"""Where the finished steps' folders are kept, below it their paths under outputs/."""
MAX_BYTES = 2_000_000
"""The largest file kept as it is [bytes] (a scoring's predictions.npz is ~0.3 MB)."""
#: Steps whose outputs are the records or their measurement: made again, never kept.
NOT_KEPT = ("generate", "generate_more", "measure_more")


def queue() -> list:
    """The steps of the queue of record, ``recipe_run.py --with-benchmark --more-records``."""
    from benchmarks.recipe_run import plan

    return plan(Path("outputs/v3"), Path("data/benchmark_schema2_1.h5"),
                with_benchmark=True, more_records=True)


def finished_folders(steps) -> list[Path]:
    """The folder under outputs/ of every finished step (its output's folder)."""
    out = []
    for step in steps:
        if step.name in NOT_KEPT or not step.is_done():
            continue
        folder = Path(step.done).parent
        if folder.parts[:1] == OUTPUTS.parts and folder not in out:
            out.append(folder)
    return out


def kept_files(folder: Path) -> list[Path]:
    """What is kept of a finished step's folder (see the module docstring)."""
    files = []
    for path in sorted(folder.rglob("*")):
        if not path.is_file() or path.suffix == ".log" or path.name.startswith("."):
            continue
        if "checkpoints" in path.parts:
            if path.relative_to(folder).as_posix() == "checkpoints/best.pt":
                files.append(path)
            continue
        if ".hydra" in path.parts or path.stat().st_size > MAX_BYTES:
            continue
        files.append(path)
    return files


def keep(folders, kept: Path = KEPT, dry_run: bool = False) -> list[Path]:
    """Copy each folder's kept files to ``kept`` (a training's best.pt stripped), each
    only where it is not already there as it is; the files written."""
    from models.learned.checkpoint import publish_checkpoint

    written = []
    for folder in folders:
        for path in kept_files(folder):
            dest = kept / path.relative_to(OUTPUTS)
            is_network = path.name == "best.pt"
            if dest.is_file() and (is_network or dest.read_bytes() == path.read_bytes()):
                continue  # a network's stripped copy is made once: it is not rewritten
            written.append(dest)
            if dry_run:
                continue
            dest.parent.mkdir(parents=True, exist_ok=True)
            if is_network:
                publish_checkpoint(path, dest)
            else:
                shutil.copy2(path, dest)
    return written


def restore(kept: Path = KEPT, outputs: Path = OUTPUTS, dry_run: bool = False) -> list[Path]:
    """Copy every kept file back under ``outputs`` where it is missing; those copied."""
    copied = []
    for path in sorted(p for p in kept.rglob("*") if p.is_file()):
        dest = outputs / path.relative_to(kept)
        if dest.exists():
            continue
        copied.append(dest)
        if not dry_run:
            dest.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(path, dest)
    return copied


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("action", choices=("keep", "restore"))
    parser.add_argument("--dry-run", action="store_true", help="say what, copy nothing")
    args = parser.parse_args(argv)
    if args.action == "keep":
        folders = finished_folders(queue())
        files = keep(folders, dry_run=args.dry_run)
        print(f"{len(folders)} finished steps' folders; {len(files)} files "
              f"{'to keep' if args.dry_run else 'kept'} under {KEPT}")
    else:
        files = restore(dry_run=args.dry_run)
        print(f"{len(files)} files {'to restore' if args.dry_run else 'restored'} under "
              f"{OUTPUTS}")
    for path in files:
        print(f"  {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
