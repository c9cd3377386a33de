"""Where a benchmark's results come from: the commit they were scored at and the files
they scored.

:func:`commit_state` is the repository's HEAD and whether tracked files differed from it;
:func:`provenance` adds the sha256 of each checkpoint scored and of its run's
``splits.json``. Every row of ``benchmarks/diagnosis.py``'s and
``benchmarks/encoder_axis.py``'s ``results.json`` carries one; ``benchmarks/seed_spread.py``
records the commit it joined its runs at.
"""

from __future__ import annotations

from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def commit_state() -> dict:
    """``commit``: the repository's HEAD, and ``dirty``: whether tracked files differed
    from it; both None outside a git checkout."""
    import subprocess

    def git(*argv):
        try:
            done = subprocess.run(["git", "-C", str(REPO), *argv], capture_output=True,
                                  text=True, timeout=60)
        except (OSError, subprocess.SubprocessError):
            return None
        return done.stdout.strip() if done.returncode == 0 else None

    commit = git("rev-parse", "HEAD")
    status = git("status", "--porcelain", "--untracked-files=no") if commit else None
    return {"commit": commit, "dirty": None if status is None else bool(status)}


def provenance(checkpoints=()) -> dict:
    """Where a row of ``results.json`` comes from: :func:`commit_state`, and the sha256 of
    each checkpoint scored and of its run's ``splits.json`` (None where the file is gone),
    each named by its path from the repository root (as given where it lies outside)."""
    import hashlib

    def name(path) -> str:
        path = Path(path).resolve()
        return path.relative_to(REPO).as_posix() if path.is_relative_to(REPO) else str(path)

    def sha256(path):
        return hashlib.sha256(Path(path).read_bytes()).hexdigest() \
            if Path(path).is_file() else None

    runs = [Path(c).resolve().parent.parent / "splits.json" for c in checkpoints]
    return {**commit_state(), "checkpoints": {name(c): sha256(c) for c in checkpoints},
            "splits": {name(q): sha256(q) for q in runs}}
