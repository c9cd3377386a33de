"""benchmarks/carry_runs.py: a finished step's small outputs kept in the repository and
put back on a fresh machine, so the queue skips it there; no training state, no log, no
records."""

import torch

from benchmarks.support.steps import Step
from models.learned.checkpoint import load_checkpoint, save_checkpoint
from tests.conftest import load_benchmark


def _finished_training(folder):
    save_checkpoint(folder / "checkpoints" / "best.pt",
                    {"model": {"w": torch.ones(3)}, "meta": {"fs": 1.0}, "config": {},
                     "optimizer": {"state": torch.zeros(1000)}, "epoch": 4})
    save_checkpoint(folder / "checkpoints" / "last.pt", {"model": {}, "optimizer": {}})
    for name in ("test_metrics.json", "splits.json", "metrics.csv"):
        (folder / name).write_text("{}")
    (folder / ".hydra").mkdir()
    (folder / ".hydra" / "config.yaml").write_text("x: 1")
    (folder / "train.log").write_text("epoch 1")
    (folder / "huge.npz").write_bytes(b"0" * 2_000_001)


def test_a_finished_step_is_kept_stripped_and_restored_where_missing(tmp_path, monkeypatch):
    carry = load_benchmark("carry_runs")
    monkeypatch.chdir(tmp_path)
    training = carry.OUTPUTS / "bench" / "train_fold0"
    _finished_training(training)
    scoring = carry.OUTPUTS / "bench" / "fold0_cnn"
    scoring.mkdir(parents=True)
    (scoring / "results.md").write_text("| a |")
    (scoring / "predictions.npz").write_bytes(b"rows")
    steps = [Step("train_fold0", ["x"], training / "test_metrics.json"),
             Step("cnn_fold0", ["x"], scoring / "results.md"),
             Step("cnn_fold1", ["x"], carry.OUTPUTS / "bench" / "fold1_cnn" / "results.md"),
             Step("generate", ["x"], carry.OUTPUTS / "records.h5")]
    (carry.OUTPUTS / "records.h5").write_bytes(b"records")
    folders = carry.finished_folders(steps)
    assert folders == [training, scoring]  # not the unfinished one, not the records
    kept = tmp_path / "kept"
    written = carry.keep(folders, kept)
    names = sorted(p.relative_to(kept).as_posix() for p in written)
    assert names == ["bench/fold0_cnn/predictions.npz", "bench/fold0_cnn/results.md",
                     "bench/train_fold0/checkpoints/best.pt", "bench/train_fold0/metrics.csv",
                     "bench/train_fold0/splits.json", "bench/train_fold0/test_metrics.json"]
    network = load_checkpoint(kept / "bench/train_fold0/checkpoints/best.pt")
    assert "optimizer" not in network and torch.equal(network["model"]["w"], torch.ones(3))
    assert carry.keep(folders, kept) == []  # nothing new: nothing written again
    (scoring / "results.md").write_text("| b |")  # a file that changed is kept again
    assert carry.keep(folders, kept) == [kept / "bench/fold0_cnn/results.md"]

    # a fresh machine: nothing under outputs/ but what is restored
    fresh = tmp_path / "fresh"
    restored = carry.restore(kept, fresh)
    assert sorted(p.relative_to(fresh).as_posix() for p in restored) == names
    assert Step("train_fold0", ["x"], fresh / "bench/train_fold0/test_metrics.json").is_done()
    assert carry.restore(kept, fresh) == []  # what is there is left as it is


def test_the_queue_kept_is_the_queue_of_record():
    carry = load_benchmark("carry_runs")
    names = [s.name for s in carry.queue()]
    assert {"train_fold0", "cnn_fold0", "val_reference", "baselines_fold0",
            "train_more"} <= set(names)
    assert set(carry.NOT_KEPT) <= set(names)
