"""train.py: a tiny run learns and writes its outputs; resume, determinism, bad input."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_dir

import train
from datasets.store import load_arrays
from models.base import Records
from models.learned.checkpoint import load_checkpoint
from models.learned.cnn_diagnoser import CNNDiagnoser
from tests.conftest import load_benchmark, load_experiment

REPO = Path(__file__).resolve().parents[1]
FS, N_SAMPLES = 5120.0, 1024
FREQS = np.array([170.0, 290.0, 410.0, 530.0, 650.0, 770.0])
"""Each fault kind of the synthetic task is a sine at its own frequency [Hz]."""
CLASSES = [0, 1, 2, 4, 8, 16, 32, 9, 18, 36, 24]
RPM = [600.0, 800.0, 1000.0, 1200.0]


def write_learnable_dataset(path: Path, n: int, seed: int = 0) -> Path:
    """A dataset file whose classes can be learnt: kind k adds a sine at FREQS[k].

    Through datasets.store's own writer. The fluctuation is 1 % of the
    nominal carrier speed: the sines of the kinds present (amplitudes 0.5
    to 1.5, random phases) plus white noise of standard deviation 0.5; a
    kind's contribution is its share of the sines' power.
    """
    from datasets.labels import SEVERITY_FIELDS, multi_hot
    from datasets.store import PartStore, assemble

    rng = np.random.default_rng(seed)
    t = np.arange(N_SAMPLES) / FS
    parts = PartStore(path)
    parts.open("learnable", "learnable: true\n", overwrite=True)
    for i in range(n):
        cid = int(rng.choice(CLASSES))
        kinds = multi_hot(cid)
        amp = rng.uniform(0.5, 1.5, 6) * kinds
        x = (amp[:, None] * np.sin(2 * np.pi * FREQS[:, None] * t
                                   + rng.uniform(0, 2 * np.pi, (6, 1)))).sum(0)
        x += 0.5 * rng.standard_normal(N_SAMPLES)
        rpm, torque = float(rng.choice(RPM)), float(rng.choice([20.0, 80.0]))
        omega = rpm * 2 * np.pi / 60 * 17 / 108
        power = amp ** 2
        labels = {"kinds": kinds, "class_id": cid,
                  "contributions": (power / max(power.sum(), 1e-12)).astype(np.float32),
                  "planet": np.where(kinds > 0, 0, -1).astype(np.int8),
                  **{name: np.full(6, np.nan, np.float32) for name in SEVERITY_FIELDS}}
        parts.write({"index": i, "signal": (omega * 0.01 * x).astype(np.float32),
                     "nominal_speed": omega, "labels": labels, "operating": (rpm, torque),
                     "case": {"name": f"learnable {i}"}, "seed": i, "simulations": 1,
                     "seconds": 0.0})
    assemble(parts, range(n), fs=FS, config_yaml="learnable: true\n", fingerprint="learnable")
    parts.remove()
    return path


@pytest.fixture(scope="module")
def learnable(tmp_path_factory) -> Path:
    return write_learnable_dataset(tmp_path_factory.mktemp("train") / "learnable.h5", 160)


@pytest.fixture(autouse=True, scope="module")
def one_thread(torch_one_thread):
    """Every test here runs torch on one thread (tests/conftest.py)."""


def compose_train(path, *overrides):
    with initialize_config_dir(config_dir=str(REPO / "configs"), version_base="1.3"):
        return compose(config_name="train", overrides=[
            f"data.paths=[{path}]", "data.batch_size=16", "optimizer.lr=3e-3",
            "trainer.progress=false", "trainer.device=cpu", *overrides])


def weights(ckpt: Path) -> dict:
    return load_checkpoint(ckpt)["model"]


def same_weights(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)


def test_the_default_config_composes():
    with initialize_config_dir(config_dir=str(REPO / "configs"), version_base="1.3"):
        cfg = compose(config_name="train")
        order = compose(config_name="train", overrides=["data=order", "model=wdcnn_small",
                                                        "optimizer=sgd", "trainer=debug"])
    assert list(cfg.data.paths) == ["data/small.h5"] and cfg.data.split.by == "record"
    assert cfg.model.net.first_kernel == 64 and cfg.model.net.first_stride == 16
    assert cfg.trainer.device == "auto" and cfg.trainer.resume is None
    assert order.data.order_domain and order.data.length == 2048
    assert order.model.net.first_stride == 8 and order.optimizer.name == "sgd"


def test_a_few_epochs_learn_beat_chance_and_write_every_output(learnable, tmp_path):
    cfg = compose_train(learnable, "trainer.max_epochs=8", "trainer.patience=null")
    summary = train.train(cfg, tmp_path)
    for name in (".hydra/config.yaml", "checkpoints/best.pt", "checkpoints/last.pt",
                 "metrics.csv", "splits.json", "test_metrics.json", "test_predictions.npz",
                 "confusion.png", "curves.png"):
        assert (tmp_path / name).is_file(), name
    rows = train.read_metrics(tmp_path / "metrics.csv")
    assert [r["epoch"] for r in rows] == list(range(1, 9))
    assert rows[-1]["train_loss"] < 0.5 * rows[0]["train_loss"]
    assert rows[-1]["val_loss"] < rows[0]["val_loss"]
    # The checkpoint is the validation-best epoch.
    best = min(rows, key=lambda r: r["val_loss"])
    assert summary["best_epoch"] == best["epoch"]
    # Honest split: disjoint, by record, and the test metrics are about test records only.
    splits = json.loads((tmp_path / "splits.json").read_text())
    ids = [set(splits[k]) for k in ("train", "val", "test")]
    assert not (ids[0] & ids[1] or ids[0] & ids[2] or ids[1] & ids[2])
    pred = np.load(tmp_path / "test_predictions.npz")
    assert sorted(pred["record"].tolist()) == sorted(splits["test"])
    saved = json.loads((tmp_path / "test_metrics.json").read_text())
    m, chance = saved["metrics"], saved["chance"]["exact_match"]
    # measured: exact match 0.96, macro-F1 0.98, contribution MAE 0.06, against 0.125 for chance
    assert m["exact_match"] >= max(3 * chance, 0.4), saved
    assert m["macro_f1"] > 0.6
    assert set(m["per_kind"]) == {"distributed_inner", "distributed_outer", "distributed_ball",
                                  "localized_inner", "localized_outer", "localized_ball"}
    assert all({"precision", "recall", "auroc"} <= set(v) for v in m["per_kind"].values())
    assert 0 <= m["contribution_mae"] < 0.5
    # what the run cost: the process's peak memory when it ended (it only grows; torch
    # alone takes more than 50 MiB), in MiB
    import resource

    assert saved["train_seconds"] > 0
    assert 50 < saved["peak_memory_mib"] <= resource.getrusage(
        resource.RUSAGE_SELF).ru_maxrss / 1024
    # The checkpoint serves the diagnoser face (for the benchmark).
    diag = CNNDiagnoser.from_checkpoint(tmp_path / "checkpoints" / "best.pt", device="cpu")
    assert diag.thresholds_.shape == (6,) and diag.input_length_ == N_SAMPLES


def test_thresholds_tuned_on_validation_go_into_the_checkpoint(learnable, tmp_path):
    cfg = compose_train(learnable, "trainer.max_epochs=3", "trainer.patience=null",
                        "model.tune_thresholds=true")
    summary = train.train(cfg, tmp_path)
    tuned = np.array(summary["thresholds"])
    assert tuned.shape == (6,) and not np.allclose(tuned, 0.5)
    # Chosen on the validation records: the F1-best threshold of their scores.
    from models.base import Records, best_threshold

    diag = CNNDiagnoser.from_checkpoint(tmp_path / "checkpoints" / "best.pt", device="cpu")
    np.testing.assert_allclose(diag.thresholds_, tuned)
    val = json.loads((tmp_path / "splits.json").read_text())["val"]
    with h5py.File(learnable) as f:
        ias = f["signals"][val].astype(np.float64) + f["records/nominal_speed"][val][:, None]
        kinds = f["labels/kinds"][val].astype(bool)
    scores = diag.predict(Records(ias, FS)).scores
    expected = [best_threshold(scores[:, k], kinds[:, k]) for k in range(6)]
    np.testing.assert_allclose(tuned, expected, atol=1e-4)


def test_resume_continues_exactly_and_runs_are_deterministic(learnable, tmp_path,
                                                              monkeypatch):
    epochs = ("trainer.max_epochs=4", "trainer.patience=null", "model=wdcnn_small",
              "data.length=512")
    full = tmp_path / "full"
    train.train(compose_train(learnable, *epochs), full)
    again = tmp_path / "again"
    train.train(compose_train(learnable, *epochs), again)
    # Same seed, same CPU: identical weights and metrics.
    assert same_weights(weights(full / "checkpoints/last.pt"),
                        weights(again / "checkpoints/last.pt"))
    drop = ("seconds",)
    rows_full = [{k: v for k, v in r.items() if k not in drop}
                 for r in train.read_metrics(full / "metrics.csv")]
    assert rows_full == [{k: v for k, v in r.items() if k not in drop}
                         for r in train.read_metrics(again / "metrics.csv")]

    # A run killed during epoch 3 of 4 (after training, before its checkpoint), resumed
    # from its last.pt, ends exactly where the uninterrupted one did.
    part = tmp_path / "part"
    append = train.MetricsCSV.append

    def killed_in_epoch_3(self, row):
        if row["epoch"] == 3:
            raise KeyboardInterrupt
        append(self, row)

    with monkeypatch.context() as m:
        m.setattr(train.MetricsCSV, "append", killed_in_epoch_3)
        assert train.run(compose_train(learnable, *epochs), part) == train.EXIT_INTERRUPTED
    state = load_checkpoint(part / "checkpoints/last.pt")
    assert state["epoch"] == 2 and {"optimizer", "scheduler", "rng", "best", "config"} <= \
        set(state)
    assert len(train.read_metrics(part / "metrics.csv")) == 2
    with pytest.raises(ValueError, match=r"optimizer\.scheduler='cosine' there, 'none' here"):
        train.train(compose_train(learnable, *epochs, "optimizer.scheduler=none",
                                  f"trainer.resume={part}"), tmp_path / "x")
    summary = train.train(compose_train(learnable, *epochs, f"trainer.resume={part}"),
                          tmp_path / "unused")
    assert summary["run_dir"] == str(part) and summary["epochs_run"] == 4
    # the resumed process trained 2 epochs; the run's epochs' time counts all 4
    import csv

    with open(part / "metrics.csv") as f:
        seconds = [float(row["seconds"]) for row in csv.DictReader(f)]
    assert len(seconds) == 4 and summary["epochs_seconds"] == pytest.approx(sum(seconds))
    assert min(seconds) > 0 and summary["train_seconds"] > 0
    assert not (tmp_path / "unused").exists()
    for name in ("last.pt", "best.pt"):
        assert same_weights(weights(full / "checkpoints" / name),
                            weights(part / "checkpoints" / name)), name
    rows = [{k: v for k, v in r.items() if k not in drop}
            for r in train.read_metrics(part / "metrics.csv")]
    assert rows == rows_full


def test_order_domain_and_split_by_operating(learnable, tmp_path):
    cfg = compose_train(learnable, "data.order_domain=true", "data.samples_per_rev=1024",
                        "data.length=256", "model=wdcnn_small", "data.split.by=operating",
                        "trainer.max_epochs=1")
    summary = train.train(cfg, tmp_path)
    assert summary["input_length"] == 256 and summary["split_by"] == "operating"
    splits = json.loads((tmp_path / "splits.json").read_text())
    with h5py.File(learnable, "r") as f:
        rpm = f["operating/input_speed_rpm"][:]
    assert rpm[splits["test"]].min() > rpm[splits["val"]].max() > rpm[splits["train"]].max()
    with pytest.raises(ValueError, match=r"data\.length = null with data\.order_domain"):
        train.train(compose_train(learnable, "data.order_domain=true",
                                  "data.samples_per_rev=1024"), tmp_path / "b")


def test_the_spectral_network_trains_and_its_checkpoint_reloads(learnable, tmp_path):
    from models.learned.cnn_diagnoser import CNNDiagnoser

    cfg = compose_train(learnable, "data.order_domain=true", "data.samples_per_rev=1024",
                        "data.length=256", "model=wdcnn_spectral", "model.net.channels=[8,16]",
                        "model.net.first_stride=16", "model.net.spectrum_bins=64",
                        "trainer.max_epochs=1")
    summary = train.train(cfg, tmp_path)
    assert summary["input_length"] == 256
    diag = CNNDiagnoser.from_checkpoint(tmp_path / "checkpoints" / "best.pt", device="cpu")
    assert diag.model_.spectrum_bins == 64 and diag.model_.input_length == 256


def test_the_welch_network_trains_on_crops_and_reads_longer_records(learnable, tmp_path):
    from models.learned.cnn_diagnoser import CNNDiagnoser

    cfg = compose_train(learnable, "data.order_domain=true", "data.samples_per_rev=1024",
                        "data.length=256", "model=wdcnn_welch", "model.net.channels=[8,16]",
                        "model.net.first_stride=16", "model.net.spectrum_bins=64",
                        "model.net.spectrum_segment=128", "model.net.spectrum_hop=32",
                        "trainer.max_epochs=1")
    assert train.train(cfg, tmp_path)["input_length"] == 256
    diag = CNNDiagnoser.from_checkpoint(tmp_path / "checkpoints" / "best.pt", device="cpu")
    assert diag.model_.fixed_length is None and diag.model_.spectrum_segment == 128
    with torch.no_grad():
        presence, _ = diag.model_(torch.randn(2, 1, 1000))
    assert presence.shape == (2, 6)

    # The benchmark reads its test split whole, with thresholds re-tuned on the run's
    # validation split read whole (noise of its own stream), never on the test split.
    bench = load_benchmark("diagnosis")
    out = tmp_path / "bench"
    assert bench.main(["--data", str(learnable), "--out", str(out), "--methods", "cnn",
                       "--cnn-checkpoint", str(tmp_path / "checkpoints" / "best.pt"),
                       "--cnn-whole", "--cnn-tune-snr", "0", "--snr", "inf",
                       "--no-operating-split"]) == 0
    row, = json.loads((out / "results.json").read_text())
    assert row["thresholds_tuned_on"] == "validation at 0.0 dB, read as scored"
    splits = json.loads((tmp_path / "splits.json").read_text())
    data = load_arrays(learnable)
    val = np.asarray(splits["val"])
    diag.length, diag.whole = None, True
    diag.tune_thresholds(bench.noisy(Records.from_arrays(data, val), 0.0, 2, val),
                         {"kinds": data["kinds"][val]})
    np.testing.assert_allclose(row["thresholds"], diag.thresholds_)
    assert row["n_test"] == len(splits["test"]) and row["cnn_networks"] == 1
    # An ensemble of the network with itself scores as the network does.
    best = str(tmp_path / "checkpoints" / "best.pt")
    assert bench.main(["--data", str(learnable), "--out", str(out), "--methods", "cnn",
                       "--cnn-checkpoint", best, "--cnn-ensemble-with", best, "--cnn-whole",
                       "--cnn-tune-snr", "0", "--snr", "inf", "--no-operating-split"]) == 0
    pair, = json.loads((out / "results.json").read_text())
    assert pair["cnn_networks"] == 2
    np.testing.assert_allclose(pair["thresholds"], row["thresholds"])
    assert (pair["exact_match"], pair["macro_f1"]) == (row["exact_match"], row["macro_f1"])
    # benchmarks/misses.py reads a split as the benchmark does (whole, the checkpoint's
    # thresholds): its exact match on the test split is the benchmark's.
    assert bench.main(["--data", str(learnable), "--out", str(out), "--methods", "cnn",
                       "--cnn-checkpoint", best, "--cnn-whole", "--snr", "inf",
                       "--no-operating-split"]) == 0
    plain, = json.loads((out / "results.json").read_text())
    assert load_benchmark("misses").main(["--data", str(learnable), "--checkpoint", best,
                                          "--split", "test", "--snr", "inf",
                                          "--out", str(tmp_path / "misses.json")]) == 0
    missed = json.loads((tmp_path / "misses.json").read_text())["by_snr_db"]["inf"]
    assert missed["records"] == plain["n_test"]
    assert missed["exact_match"] == pytest.approx(plain["exact_match"])

    # The published checkpoint (no training state) scores as the run's own, from a run
    # directory of its own that holds the run's splits.
    from models.learned import checkpoint

    published = tmp_path / "published"
    assert checkpoint.main([best, str(published / "checkpoints" / "best.pt")]) == 0
    with pytest.raises(SystemExit):
        checkpoint.main([str(tmp_path / "missing.pt"), str(tmp_path / "out.pt")])
    assert not (tmp_path / "out.pt").exists()
    (published / "splits.json").write_text((tmp_path / "splits.json").read_text())
    kept = load_checkpoint(published / "checkpoints" / "best.pt")
    assert "optimizer" not in kept and "rng" not in kept and kept["meta"] == load_checkpoint(
        best)["meta"]
    assert (published / "checkpoints" / "best.pt").stat().st_size < Path(best).stat().st_size
    assert bench.main(["--data", str(learnable), "--out", str(out), "--methods", "cnn",
                       "--cnn-checkpoint", str(published / "checkpoints" / "best.pt"),
                       "--cnn-whole", "--snr", "inf", "--no-operating-split"]) == 0
    again, = json.loads((out / "results.json").read_text())
    assert (again["exact_match"], again["macro_f1"], again["contribution_mae"]) == (
        plain["exact_match"], plain["macro_f1"], plain["contribution_mae"])


def test_extra_inputs_train_and_the_diagnoser_reads_them_as_train_py_did(learnable, tmp_path):
    """data.scalars and data.record_spectrum: the network reads them (n_scalars,
    record_spectrum_bins), the checkpoint names them, and a diagnoser loaded from it scores
    the test split's centre crops as train.py's own test did, so both paths measure the
    same scalars and spectra."""
    cfg = compose_train(learnable, "data.order_domain=true", "data.samples_per_rev=1024",
                        "data.length=256", "model=wdcnn_welch", "model.net.channels=[8,16]",
                        "model.net.first_stride=16", "model.net.spectrum_bins=64",
                        "model.net.spectrum_segment=128", "model.net.spectrum_hop=32",
                        "data.scalars=[mean_speed,log_rms,load_torque]",
                        "+data.record_spectrum={nfft:1024,bins:128}",
                        "trainer.max_epochs=2")
    train.train(cfg, tmp_path)
    best = tmp_path / "checkpoints" / "best.pt"
    meta = load_checkpoint(best)["meta"]
    assert meta["net"]["n_scalars"] == 3
    assert meta["preprocess"]["scalars"] == ["mean_speed", "log_rms", "load_torque"]
    assert meta["net"]["record_spectrum_bins"] == 128
    assert meta["preprocess"]["record_spectrum"] == {"nfft": 1024, "bins": 128,
                                                     "floor_db": -60.0}
    diag = CNNDiagnoser.from_checkpoint(best, device="cpu")
    assert diag.model_.n_scalars == 3 and diag.model_.record_spectrum_bins == 128
    saved = np.load(tmp_path / "test_predictions.npz")
    data = load_arrays(learnable)
    records = Records.from_arrays(data, saved["record"])
    np.testing.assert_allclose(diag.record_outputs(records)[0], saved["scores"], rtol=1e-4,
                               atol=1e-6)
    with pytest.raises(ValueError, match=r"data\.scalars = \['rpm'\]: accepted distinct "
                                         "names of"):
        train.train(compose_train(learnable, "data.scalars=[rpm]"), tmp_path / "bad")


def test_a_run_with_the_healthy_reference_carries_it_to_the_diagnoser(single_fault_dataset,
                                                                     tmp_path):
    """data.healthy_reference: the reference is simulated at the file's conditions, the
    network reads two rows of record spectrum, the checkpoint holds the reference, and a
    diagnoser loaded from it scores the test split as train.py's own test did."""
    cfg = compose_train(single_fault_dataset, "data.length=4096", "model.net.channels=[8,16]",
                        "+data.record_spectrum={nfft:16384,bins:128}",
                        "data.healthy_reference=true", "trainer.max_epochs=1")
    train.train(cfg, tmp_path)
    best = tmp_path / "checkpoints" / "best.pt"
    meta = load_checkpoint(best)["meta"]
    assert meta["net"]["record_spectrum_inputs"] == 2
    assert len(meta["preprocess"]["healthy_reference"]["conditions"]) == 4
    diag = CNNDiagnoser.from_checkpoint(best, device="cpu")
    saved = np.load(tmp_path / "test_predictions.npz")
    records = Records.from_arrays(load_arrays(single_fault_dataset), saved["record"])
    np.testing.assert_allclose(diag.record_outputs(records)[0], saved["scores"], rtol=1e-4,
                               atol=1e-6)
    # experiments/reference_mismatch.py: factor 1 rebuilds the checkpoint's own reference and
    # scores as misses.py does; another load gives another reference.
    mismatch, misses = load_experiment("reference_mismatch"), load_benchmark("misses")
    own = diag.reference()
    same = mismatch.mismatched_reference(single_fault_dataset, own)
    np.testing.assert_array_equal(same.spectra, own.spectra)
    heavier = mismatch.mismatched_reference(single_fault_dataset, own, load_factor=1.3)
    assert np.abs(heavier.spectra - own.spectra).max() > 0.1  # dB
    common = ["--data", str(single_fault_dataset), "--checkpoint", str(best), "--snr", "inf"]
    assert mismatch.main([*common, "--load-factor", "1", "1.3", "--speed-factor", "1.02",
                          "--out", str(tmp_path / "mismatch.json")]) == 0
    assert misses.main([*common, "--out", str(tmp_path / "misses.json")]) == 0
    variants = json.loads((tmp_path / "mismatch.json").read_text())["variants"]
    assert [(v["changed"], v["factor"]) for v in variants] == [("load", 1.0), ("load", 1.3),
                                                               ("speed", 1.02)]
    plain = json.loads((tmp_path / "misses.json").read_text())["by_snr_db"]["inf"]
    assert variants[0]["by_snr_db"]["inf"]["exact_match"] == pytest.approx(plain["exact_match"])
    with pytest.raises(SystemExit):
        mismatch.main([*common, "--load-factor", "3"])
    with pytest.raises(train.ConfigError, match="data.healthy_reference = simulated needs "
                                                "data.record_spectrum"):
        train.train(compose_train(single_fault_dataset, "data.healthy_reference=true"),
                    tmp_path / "bad")
    with pytest.raises(train.ConfigError, match="data.healthy_reference = 'yes': accepted "
                                                "false, true"):
        train.train(compose_train(single_fault_dataset, "data.healthy_reference=yes"),
                    tmp_path / "bad")


def test_bad_input_gets_a_clear_error(learnable, tmp_path, capsys):
    missing = tmp_path / "nowhere.h5"
    with pytest.raises(FileNotFoundError, match="nowhere.h5 does not exist"):
        train.train(compose_train(missing), tmp_path / "a")
    assert train.run(compose_train(missing), tmp_path / "a") == train.EXIT_CONFIG
    err = capsys.readouterr().err.strip()
    assert err.startswith("train: data.paths: dataset file") and "\n" not in err

    old = tmp_path / "old.h5"
    old.write_bytes(learnable.read_bytes())
    with h5py.File(old, "r+") as f:
        f.attrs["schema_version"] = "0.9"
    with pytest.raises(ValueError, match="schema_version '0.9', expected"):
        train.train(compose_train(old), tmp_path / "b")

    # WDCNN's defaults need 512 samples.
    with pytest.raises(ValueError, match=r"data\.length = 256: the CNN needs inputs of at "
                                         r"least 512 samples"):
        train.train(compose_train(learnable, "data.length=256"), tmp_path / "c")
    with pytest.raises(ValueError, match=r"data\.window = 100: the CNN needs inputs of at "
                                         r"least 128"):
        train.train(compose_train(learnable, "model=wdcnn_small", "data.window=100"),
                    tmp_path / "c")
    with pytest.raises(ValueError, match=r"data: length = 5000: accepted 1 <= length <= 1024"):
        train.train(compose_train(learnable, "data.length=5000"), tmp_path / "d")
    with pytest.raises(ValueError, match="the val split is empty"):
        train.train(compose_train(learnable, "data.split.fractions=[0.8,0,0.2]"),
                    tmp_path / "e")
    with pytest.raises(FileNotFoundError, match="trainer.resume"):
        train.train(compose_train(learnable, f"trainer.resume={tmp_path / 'none'}"),
                    tmp_path / "f")
    with pytest.raises(ValueError, match="optimizer.name = 'adam'"):
        train.train(compose_train(learnable, "optimizer.name=adam"), tmp_path / "g")
    with pytest.raises(ValueError, match="trainer.monitor = 'accuracy'"):
        train.train(compose_train(learnable, "trainer.monitor=accuracy"), tmp_path / "h")


def test_another_datasets_package_is_refused(monkeypatch):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "datasets.torch_dataset"
                        else real(name, *a))
    with pytest.raises(ImportError, match="not this project's datasets package"):
        train.check_datasets_package()


def test_the_cli_trains_into_the_hydra_run_directory(learnable, tmp_path, monkeypatch):
    # `python train.py ...`, in this process (a subprocess costs seconds of imports).
    run_dir = tmp_path / "run"
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "argv", [
        "train.py", f"data.paths=[{learnable}]", "trainer=debug", "trainer.max_epochs=1",
        "trainer.device=cpu", "model=wdcnn_small", f"hydra.run.dir={run_dir}"])
    train.main()
    assert (run_dir / ".hydra" / "config.yaml").is_file()
    assert (run_dir / ".hydra" / "overrides.yaml").is_file()
    summary = json.loads((run_dir / "test_metrics.json").read_text())
    # Hydra hands train.py an absolute directory; the JSON names it from the working one.
    assert summary["epochs_run"] == 1 and summary["run_dir"] == "run"
    monkeypatch.setattr(sys, "argv", [
        "train.py", f"data.paths=[{tmp_path / 'missing.h5'}]", f"hydra.run.dir={tmp_path}/b"])
    with pytest.raises(SystemExit) as exc:
        train.main()
    assert exc.value.code == train.EXIT_CONFIG


@pytest.fixture(scope="module")
def schema2_dataset(tmp_path_factory) -> Path:
    """Twelve generated schema-2 records (realistic effects, units, references), 0.4 s."""
    from datasets.generate import generate
    from datasets.schema import load_config

    out = tmp_path_factory.mktemp("schema2") / "s2.h5"
    with initialize_config_dir(config_dir=str(REPO / "configs"), version_base="1.3"):
        cfg = compose(config_name="generate", overrides=[
            "dataset=small", "dataset.n_records=12", "executor=serial",
            "executor.progress=false", "signal.duration=0.4", "dataset.coherence_nperseg=512",
            "operating.levels=2", f"dataset.output={out}"])
    assert generate(load_config(cfg)).written == 12
    return out


def test_a_schema_2_file_trains_on_the_measured_ias_with_noise_on_its_references(
        schema2_dataset, tmp_path):
    cfg = compose_train(schema2_dataset, "data.measured=true", "data.noise_on=reference",
                        "data.snr_db=10", "data.eval_snr_db=10", "data.split.by=unit",
                        "model=wdcnn_small", "trainer.max_epochs=1", "trainer.patience=null")
    data = train.build_data(cfg)
    for name in ("train", "val", "test"):
        assert data[name].measure and data[name].snr_on == "reference"
    units = {name: set(data[name].table.unit[data["splits"][name]].tolist())
             for name in ("train", "val", "test")}
    assert not (units["train"] & units["val"]) and not (units["train"] & units["test"])
    train.train(cfg, tmp_path)
    assert (tmp_path / "test_metrics.json").is_file()
    with pytest.raises(train.ConfigError, match="data.noise_on = 'sensor'"):
        train.train(compose_train(schema2_dataset, "data.noise_on=sensor"), tmp_path / "x")
    with pytest.raises(train.ConfigError, match="data.measured = 'yes'"):
        train.train(compose_train(schema2_dataset, "data.measured=yes"), tmp_path / "y")
    with pytest.raises(train.ConfigError, match="data.contribution_label = 'power'"):
        train.train(compose_train(schema2_dataset, "data.contribution_label=power"),
                    tmp_path / "z")
    coherence = train.build_data(compose_train(schema2_dataset, "data.split.by=unit",
                                               "data.contribution_label=coherence"))
    ids = coherence["train"].records
    np.testing.assert_array_equal(coherence["train"].labels()["contributions"],
                                  coherence["train"].table.contributions_coherence[ids])


def test_a_run_read_against_each_records_stored_reference(schema2_dataset, tmp_path):
    """data.healthy_reference=stored: each record's spectrum row is read against its own
    stored healthy run, the checkpoint says so, and a diagnoser loaded from it scores the
    test split as train.py's own test did when given the records' references (and refuses
    records without them)."""
    cfg = compose_train(schema2_dataset, "data.split.by=unit", "model=wdcnn_small",
                        "data.length=512", "+data.record_spectrum={nfft:2048,bins:128}",
                        "data.healthy_reference=stored", "trainer.max_epochs=1",
                        "trainer.patience=null")
    data = train.build_data(cfg)
    item = data["test"][0]
    assert item["record_spectrum"].shape == (2, 128)
    # Caching the encoder's measured IAS serves the same items, noise and all.
    reading = ("data.measured=true", "data.snr_db=[-10.0,40.0]", "data.split.by=unit",
               "data.length=512", "+data.record_spectrum={nfft:2048,bins:128}",
               "data.healthy_reference=stored")
    plain = train.build_data(compose_train(schema2_dataset, *reading))
    cached = train.build_data(compose_train(schema2_dataset, *reading,
                                            "data.cache_measured=true"))
    for epoch in (0, 1, 0):
        plain["train"].set_epoch(epoch)
        cached["train"].set_epoch(epoch)
        for i in range(len(plain["train"])):
            a, b = plain["train"][i], cached["train"][i]
            for key in ("signal", "record_spectrum"):
                assert torch.equal(a[key], b[key]), (epoch, i, key)
    assert len(cached["train"]._cache) == 2 * len(cached["train"])  # records and references
    assert not plain["train"]._cache
    train.train(cfg, tmp_path)
    best = tmp_path / "checkpoints" / "best.pt"
    meta = load_checkpoint(best)["meta"]
    assert meta["net"]["record_spectrum_inputs"] == 2
    assert meta["preprocess"]["healthy_reference"]["stored"] is True
    diag = CNNDiagnoser.from_checkpoint(best, device="cpu")
    saved = np.load(tmp_path / "test_predictions.npz")
    arrays = load_arrays(schema2_dataset, references=True)
    records = Records.from_arrays(arrays, saved["record"])
    np.testing.assert_allclose(diag.record_outputs(records)[0], saved["scores"], rtol=1e-4,
                               atol=1e-6)
    with pytest.raises(ValueError, match="against its own healthy reference: accepted "
                                         r"Records\(\.\.\., references=\.\.\.\)"):
        diag.record_outputs(Records(records.signals, records.fs, records.operating))
    with pytest.raises(train.ConfigError, match="data.healthy_reference = stored needs "
                                                "data.record_spectrum"):
        train.train(compose_train(schema2_dataset, "data.split.by=unit",
                                  "data.healthy_reference=stored"), tmp_path / "bad")


@pytest.mark.slow
def test_the_loader_cost_benchmark_times_both_sides_of_each_saving(schema2_dataset, capsys):
    import re

    from datasets.measurement import measure_file
    from datasets.store import load_arrays
    from tests.conftest import load_benchmark

    script = load_benchmark("loader_cost")
    overrides = [f"data.paths=[{schema2_dataset}]", "data.measured=true",
                 "data.cache_measured=true", "data.noise_on=reference", "data.snr_db=10",
                 "data.eval_snr_db=10", "data.split.by=unit", "data.batch_size=2",
                 "model=wdcnn_small"]
    assert script.main(["--records", "2", "--repeats", "1", *overrides]) == 1  # no cache yet
    assert "no current measurement cache" in capsys.readouterr().err
    measure_file(load_arrays(schema2_dataset, references=True), schema2_dataset)
    assert script.main(["--records", "2", "--repeats", "1", *overrides]) == 0
    out = capsys.readouterr().out
    number = r"[\d.]+"
    assert re.search(rf"validation pass: +afresh +{number} +replayed +{number}", out)
    assert re.search(rf"first read: +encoder +{number} +cache +{number} +ratio +{number}", out)
    share = re.search(r"preparing's share ([\d.]+)", out)
    assert share and 0 < float(share.group(1)) < 1
