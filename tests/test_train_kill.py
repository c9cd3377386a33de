"""train.py killed by SIGKILL at random moments, resumed each time, ends bit-identical to
an uninterrupted run (tests/test_train.py stops a run cleanly at an epoch boundary)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import train
from tests.test_train import REPO, same_weights, weights, write_learnable_dataset

EPOCHS = 10
KILLS = 3


def command(data: Path, run_dir: Path, *overrides) -> list[str]:
    return [sys.executable, "train.py", f"data.paths=[{data}]", "data.batch_size=16",
            "optimizer.lr=3e-3", "trainer.progress=false", "trainer.device=cpu",
            "trainer.num_threads=1", f"trainer.max_epochs={EPOCHS}", "trainer.patience=null",
            "model=wdcnn_small", "data.length=512", f"hydra.run.dir={run_dir}", *overrides]


def run(args) -> subprocess.CompletedProcess:
    done = subprocess.run(args, cwd=REPO, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    return done


def metrics(run_dir: Path) -> list[dict]:
    return [{k: v for k, v in row.items() if k != "seconds"}
            for row in train.read_metrics(run_dir / "metrics.csv")]


@pytest.mark.slow  # ~40 s: trains and kills the run at several points
def test_sigkill_anywhere_then_resume_ends_bit_identical(tmp_path):
    data = write_learnable_dataset(tmp_path / "learnable.h5", 160)
    whole = tmp_path / "whole"
    run(command(data, whole))
    epoch_seconds = float(np.median([r["seconds"] for r in train.read_metrics(
        whole / "metrics.csv")]))

    rng = np.random.default_rng(2026)
    part = tmp_path / "part"
    last = part / "checkpoints" / "last.pt"
    kills = []
    for k in range(KILLS):
        args = command(data, part) if k == 0 else command(
            data, tmp_path / f"resume{k}", f"trainer.resume={part}")
        before = last.stat().st_mtime_ns if last.exists() else None
        proc = subprocess.Popen(args, cwd=REPO, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
        # Let it pass at least one checkpoint of its own (so that each kill leaves
        # progress to resume from), then kill it at a random moment of the next epoch:
        # mid-batch, mid-validation, mid-write of metrics.csv or of a checkpoint.
        deadline = time.time() + 300
        while time.time() < deadline and proc.poll() is None and (
                not last.exists() or last.stat().st_mtime_ns == before):
            time.sleep(0.01)
        delay = rng.uniform(0.0, epoch_seconds)
        time.sleep(delay)
        if proc.poll() is not None:  # finished before the kill: nothing left to test
            break
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        kills.append(((part / "metrics.csv").read_text().count("\n"), delay))
    assert len(kills) == KILLS, f"the run finished before {KILLS} kills: {kills}"
    run(command(data, tmp_path / "resume_final", f"trainer.resume={part}"))

    for name in ("last.pt", "best.pt"):
        assert same_weights(weights(whole / "checkpoints" / name),
                            weights(part / "checkpoints" / name)), name
    assert metrics(part) == metrics(whole)
    assert len(metrics(part)) == EPOCHS
