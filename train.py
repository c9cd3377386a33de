"""Train the 1D-CNN diagnoser: ``python train.py [group=option] [key=value]``.

Hydra app over ``configs/train.yaml`` (groups data, model, optimizer,
trainer; see that file for examples). What a run does:

1. splits the records of ``data.paths`` into train / val / test by record
   (stratified by compound class) or by operating condition
   (:func:`datasets.splits.split_records`), and writes the split to
   ``splits.json``;
2. trains :class:`models.learned.cnn1d.WDCNN` on the training split (items served by
   :class:`datasets.torch_dataset.IASDataset`: noise at an SNR, then
   :class:`datasets.preprocess.Preprocessor`'s crops, windows and order domain,
   the path :class:`models.learned.cnn_diagnoser.CNNDiagnoser` reads records by at
   inference), on CUDA with mixed precision when present, else
   on the CPU, seeded; after every epoch it validates, appends a row to
   ``metrics.csv``, saves ``checkpoints/last.pt`` and, when the validation
   ``trainer.monitor`` improved, ``checkpoints/best.pt``; it stops early
   after ``trainer.patience`` epochs without improvement;
3. reloads ``best.pt`` and evaluates it on the **test split only**
   (:func:`models.metrics.evaluate`): ``test_metrics.json`` (exact match of
   the compound type, macro-F1, per-kind precision / recall / F1 / AUROC,
   contribution MAE, and the majority-class chance level),
   ``test_predictions.npz``, ``confusion.png`` and ``curves.png``.

Honest evaluation: the checkpoint is chosen on the validation split only,
the test split is read once, at the end, and nothing computed on it feeds
back into training or selection; val and test noise (``data.eval_snr_db``)
use their own seeds.

Every output lies in the run directory, next to Hydra's ``.hydra/config.yaml``.
``trainer.resume=<run dir or checkpoint>`` continues an interrupted run
from its ``last.pt`` (model, optimizer, scheduler, scaler, epoch, best
value, early-stopping count, RNG states), in that run's directory, and on
the CPU reproduces the uninterrupted run exactly. A bad config (missing file,
another schema version, an input too short for the network, ...) exits with
code 2 and one line naming the field.
"""

from __future__ import annotations

import importlib.util
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from models.learned import data_settings as settings
from models.learned.data_settings import ConfigError, snr_name  # noqa: F401 (the app's own)
from models.learned.metrics_file import METRIC_COLUMNS, MetricsCSV, read_metrics  # noqa: F401

EXIT_CONFIG = 2
EXIT_INTERRUPTED = 130
RESUME_MUST_MATCH = ("data", "model", "optimizer", "seed")
"""Config sections a resumed run must share with the checkpoint (trainer.* may change)."""


def check_datasets_package() -> None:
    """Fail clearly when ``import datasets`` finds another package (e.g. Hugging Face's)."""
    spec = importlib.util.find_spec("datasets")
    if spec is None or importlib.util.find_spec("datasets.torch_dataset") is None:
        where = getattr(spec, "origin", None) if spec is not None else None
        raise ImportError(
            f"`import datasets` finds {where or 'nothing'}, not this project's datasets "
            "package (Hugging Face's `datasets` may shadow it): run from the repository root "
            "or install the project with `pip install -e .`")


# -- config helpers -----------------------------------------------------------------------

def _flatten(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_flatten(v, key + "."))
        else:
            out[key] = v
    return out


def _json_safe(obj):
    if isinstance(obj, dict):
        return {str(k): _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_safe(v) for v in obj]
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return None if not math.isfinite(float(obj)) else float(obj)
    if isinstance(obj, np.ndarray):
        return _json_safe(obj.tolist())
    return obj


def _peak_memory_mib() -> float:
    """This process's peak resident memory so far [MiB] (``ru_maxrss``: KiB on Linux)."""
    import resource

    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return float(peak) / (1024.0 * 1024.0 if sys.platform == "darwin" else 1024.0)


def _shown_path(path: Path) -> str:
    """``path`` relative to the working directory when inside it (a run's JSON is then
    the same on every machine), else absolute."""
    path = Path(path).resolve()
    try:
        return str(path.relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


# -- building blocks ----------------------------------------------------------------------

def build_data(cfg) -> dict:
    """Splits and IASDatasets of the config: splits, train, val, test, input length."""
    from datasets.splits import split_records
    from datasets.torch_dataset import IASDataset

    data = cfg.data
    paths = settings.paths(data)
    # checked before any work
    noise_on, measured = settings.noise_on(data), settings.measured(data)
    label = settings.contribution_label(data)
    split = data.split
    try:
        splits = split_records(paths, fractions=tuple(split.fractions), seed=int(split.seed),
                               by=str(split.by), stratify=bool(split.stratify),
                               test_above_rpm=split.test_above_rpm,
                               val_above_rpm=split.val_above_rpm,
                               folds=split.get("folds"), fold=int(split.get("fold", 0)))
    except ValueError as err:
        raise ConfigError(f"data: {err}") from None
    if split.get("train_units") is not None or split.get("train_records") is not None:
        from datasets.splits import subsample_train

        try:  # a learning curve's point: val and test stay the whole split's
            splits["train"] = subsample_train(paths, splits["train"],
                                              records=split.get("train_records"),
                                              units=split.get("train_units"),
                                              seed=int(split.seed))
        except ValueError as err:
            raise ConfigError(f"data.split.{err}") from None
    for name in ("train", "val", "test"):
        if not splits[name].size:
            raise ConfigError(
                f"data.split: the {name} split is empty (by={split.by}, fractions="
                f"{list(split.fractions)}, {sum(s.size for s in splits.values())} records): "
                "training needs all three (checkpoints are chosen on val, scores on test)")
    extra = settings.extra_train_paths(data)
    if extra:  # more records to train on, never of a unit validated or tested on
        from datasets.splits import extra_training_records

        splits["extra_train"] = extra_training_records(paths, extra, splits)
    reference, spectrum = None, settings.record_spectrum(data)
    source = settings.healthy_reference(data)
    if source is not None and spectrum is None:
        raise ConfigError(f"data.healthy_reference = {source} needs data.record_spectrum: "
                          "accepted it only with a record spectrum")
    if source == "stored":
        from datasets.healthy_reference import StoredReference
        from datasets.splits import refuse_self_referencing_file

        for path in paths:  # a record's reference must not be a record (issue 38's guard)
            try:
                refuse_self_referencing_file(path)
            except ValueError as err:
                raise ConfigError(f"data.healthy_reference = stored: {err}") from None

        reference = StoredReference(spectrum, bool(data.order_domain), int(data.samples_per_rev))
        print("train: each record read against its own stored healthy reference", flush=True)
    elif source == "simulated":
        from datasets.healthy_reference import HealthyReference

        try:
            reference = HealthyReference.of_files(paths, spectrum, bool(data.order_domain),
                                                  int(data.samples_per_rev))
        except ValueError as err:
            raise ConfigError(f"data.{err}") from None
        print(f"train: healthy reference simulated at {len(reference.conditions)} operating "
              "conditions", flush=True)
    floor = None
    if noise_on == "healthy":
        from datasets.noise_floor import NoiseFloor

        try:
            floor = NoiseFloor.of_files(paths)
        except ValueError as err:
            raise ConfigError(f"data.noise_on: {err}") from None
    cut = None
    if noise_on == "vibration":
        from datasets.noise_floor import NOISE_CUT_FACTOR, noise_cut_hz

        try:
            cut = noise_cut_hz(paths, data.get("noise_cut_factor", NOISE_CUT_FACTOR))
        except ValueError as err:
            raise ConfigError(f"data.{err}" if str(err).startswith("noise_cut_factor")
                              else f"data.noise_on = vibration: {err}") from None
    common = dict(length=data.length, window=data.window, hop=data.hop,
                  normalize=str(data.normalize), order_domain=bool(data.order_domain),
                  samples_per_rev=int(data.samples_per_rev), scalars=settings.scalars(data),
                  record_spectrum=spectrum, healthy_reference=reference, noise_floor=floor,
                  snr_on=noise_on if noise_on in ("reference", "vibration") else "record",
                  noise_cut_hz=cut,
                  measure=measured, contribution_label=label,
                  cache_measured=settings.flag(data, "cache_measured"),
                  reference_channel=settings.reference_channel(data),
                  reference_runs=settings.reference_runs(data))
    seed = int(data.noise_seed)
    out = {"splits": splits, "paths": paths, "extra_train_paths": extra,
           "healthy_reference": reference}
    served = [*paths, *extra]  # ids into paths are the same in the concatenation
    training = np.concatenate([splits["train"], splits.get("extra_train",
                                                           np.zeros(0, np.int64))])
    try:
        out["train"] = IASDataset(served, training, crop=data.crop_train,
                                  snr_db=data.snr_db, noise_seed=seed, **common)
        out["val"] = IASDataset(paths, splits["val"], crop="center", snr_db=data.eval_snr_db,
                                noise_seed=seed + 1, **common)
        out["test"] = IASDataset(paths, splits["test"], crop="center",
                                 snr_db=data.eval_snr_db, noise_seed=seed + 2, **common)
        # The checkpoint chosen across several SNRs: the same validation records at each
        out["val_snrs"] = {snr_name(snr): IASDataset(paths, splits["val"], crop="center",
                                                     snr_db=snr, noise_seed=seed + 1,
                                                     **common)
                           for snr in settings.val_snrs(data)} or None
    except ValueError as err:
        raise ConfigError(f"data: {err}") from None
    if data.window is not None:
        out["length"], out["length_name"] = int(data.window), "data.window"
    elif data.length is not None:
        out["length"], out["length_name"] = int(data.length), "data.length"
    else:
        lengths = np.concatenate([out[s].record_lengths for s in ("train", "val", "test")])
        if lengths.min() != lengths.max():
            raise ConfigError(
                f"data.length = null with data.order_domain=true: the records span "
                f"{lengths.min()} to {lengths.max()} angle samples; accepted a data.length "
                f"<= {lengths.min()} (or data.window)")
        out["length"], out["length_name"] = int(lengths[0]), "data.length (null: the records')"
    return out


def build_model(cfg, length: int, length_name: str = "data.length"):
    """The network of ``cfg.model``, checked against the input length.

    Its ``n_scalars`` is the number of ``data.scalars``, its
    ``record_spectrum_bins`` those of ``data.record_spectrum``.
    """
    from models.learned.cnn1d import WDCNN, tied_to_length
    from models.learned.cnn_diagnoser import extra_input_sizes

    net = {**tied_to_length(settings.container(cfg.model.net), length),
           **extra_input_sizes(settings.scalars(cfg.data), settings.record_spectrum(cfg.data),
                               settings.healthy_reference(cfg.data) is not None,
                               settings.reference_channel(cfg.data))}
    try:
        model = WDCNN(**net)
    except (TypeError, ValueError) as err:
        raise ConfigError(f"model.net: {err}") from None
    try:
        model.check_length(int(length), length_name)
    except ValueError as err:
        raise ConfigError(str(err)) from None
    return model, net


def build_optimizer(cfg, model):
    """Optimizer and LR scheduler of ``cfg.optimizer`` (:mod:`models.learned.schedules`)."""
    from models.learned.schedules import optimizer_and_schedule

    try:
        return optimizer_and_schedule(model.parameters(), cfg.optimizer,
                                      int(cfg.trainer.max_epochs), str(cfg.trainer.monitor))
    except ValueError as err:
        raise ConfigError(str(err)) from None


def _stop_at_plateau(cfg) -> dict:
    """The Fitter's plateau criterion under ``optimizer.scheduler=plateau``."""
    from models.learned.schedules import plateau_stop

    try:
        return plateau_stop(cfg.optimizer)
    except ValueError as err:
        raise ConfigError(str(err)) from None


def _loader(dataset, cfg, *, train: bool, device):
    import torch

    from models.learned.training import EpochShuffle

    batch = cfg.data.batch_size
    if isinstance(batch, bool) or not isinstance(batch, int) or batch < 1:
        raise ConfigError(f"data.batch_size = {batch!r}: accepted an integer >= 1")
    return torch.utils.data.DataLoader(
        dataset, batch_size=batch,
        sampler=EpochShuffle(len(dataset), int(cfg.seed)) if train else None,
        num_workers=int(cfg.data.num_workers), pin_memory=device.type == "cuda")


# -- resume -------------------------------------------------------------------------------

def resume_checkpoint(resume) -> Path:
    """The last.pt that ``trainer.resume`` names (a run directory or a checkpoint file)."""
    path = Path(str(resume)).expanduser()
    ckpt = path / "checkpoints" / "last.pt" if path.is_dir() else path
    if not ckpt.is_file():
        raise FileNotFoundError(f"trainer.resume: {ckpt} does not exist (accepted a run "
                                "directory holding checkpoints/last.pt, or a checkpoint file)")
    return ckpt


def check_resumable(saved: dict, current: dict, ckpt: Path) -> None:
    """Raise ConfigError if the config differs from the checkpoint's outside trainer.*."""
    old = _flatten({k: saved.get(k) for k in RESUME_MUST_MATCH})
    new = _flatten({k: current.get(k) for k in RESUME_MUST_MATCH})
    diff = sorted(k for k in set(old) | set(new) if old.get(k) != new.get(k))
    if diff:
        shown = ", ".join(f"{k}={old.get(k)!r} there, {new.get(k)!r} here" for k in diff[:4])
        raise ConfigError(f"trainer.resume: {ckpt} was trained with another config ({shown}): "
                          f"accepted the same {', '.join(RESUME_MUST_MATCH)}; only trainer.* "
                          "may change")


# -- the run ------------------------------------------------------------------------------

def train(cfg, output_dir=None) -> dict:
    """Train, select on validation, evaluate on test; return a summary dict.

    ``output_dir`` is the run directory (Hydra's, from the CLI); when
    resuming, the resumed run's directory is used instead. Raises
    FileNotFoundError, ConfigError (a ValueError) or ImportError with a
    message naming the field.
    """
    check_datasets_package()
    import torch

    deterministic = torch.are_deterministic_algorithms_enabled()
    try:
        return _train(cfg, output_dir)
    finally:  # seed_everything sets a process-wide flag; callers keep theirs
        torch.use_deterministic_algorithms(deterministic)


def _train(cfg, output_dir) -> dict:
    import torch
    from omegaconf import OmegaConf

    from models.learned.checkpoint import load_checkpoint, save_checkpoint
    from models.learned.training import (
        Fitter,
        Replayed,
        by_record,
        evaluate_records,
        resolve_device,
        run_batches,
        seed_everything,
        tuned_thresholds,
    )

    config = settings.container(cfg)
    trainer = cfg.trainer
    resume_from = resume_checkpoint(trainer.resume) if trainer.resume else None
    saved = load_checkpoint(resume_from) if resume_from else None
    if saved is not None:
        check_resumable(saved.get("config", {}), config, resume_from)
        run_dir = resume_from.parent.parent
    else:
        if output_dir is None:
            raise ValueError("output_dir is needed (the Hydra run directory from the CLI)")
        run_dir = Path(output_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    hydra_cfg = run_dir / ".hydra" / "config.yaml"
    if not hydra_cfg.exists():  # called outside Hydra's CLI: keep the config anyway
        hydra_cfg.parent.mkdir(parents=True, exist_ok=True)
        hydra_cfg.write_text(OmegaConf.to_yaml(config))
    if saved is not None:
        (run_dir / "resumed.yaml").write_text(OmegaConf.to_yaml(config))

    try:
        device = resolve_device(str(trainer.device))
    except ValueError as err:
        raise ConfigError(f"trainer.{err}") from None
    if trainer.num_threads:
        torch.set_num_threads(int(trainer.num_threads))
    seed_everything(int(cfg.seed), bool(trainer.deterministic), device)
    data = build_data(cfg)
    model, net = build_model(cfg, data["length"], data["length_name"])
    model = model.to(device)
    optimizer, scheduler = build_optimizer(cfg, model)
    try:
        fitter = Fitter(model, optimizer, scheduler, device=device, amp=bool(trainer.amp),
                        contribution_weight=float(cfg.model.contribution_weight),
                        threshold=float(cfg.model.threshold),
                        max_epochs=trainer.max_epochs, patience=trainer.patience,
                        min_delta=float(trainer.min_delta), monitor=str(trainer.monitor),
                        grad_clip=trainer.grad_clip, progress=bool(trainer.progress),
                        keep_best=False, **_stop_at_plateau(cfg))
    except ValueError as err:
        raise ConfigError(f"trainer.{err}") from None
    if saved is not None:
        fitter.load_state_dict(saved)
        # Early stopping by this run's patience (it may have been raised to go on).
        fitter.plateau_reached = fitter.at_plateau()
        fitter.stopped_early = fitter.plateau_reached or (
            fitter.patience is not None and fitter.bad_epochs >= fitter.patience)
        print(f"train: resuming {resume_from} after epoch {fitter.epoch}; outputs in {run_dir}",
              flush=True)

    splits = data["splits"]
    (run_dir / "splits.json").write_text(json.dumps(
        {"paths": [str(p) for p in data["paths"]], "by": str(cfg.data.split.by),
         **({"extra_train_paths": [str(p) for p in data["extra_train_paths"]]}
            if data["extra_train_paths"] else {}),
         **{k: v.tolist() for k, v in splits.items()}}))
    meta = {"net": net, "input_length": data["length"], "fs": data["train"].fs,
            "record_samples": int(data["train"].table.n_samples),  # the records' length
            "thresholds": [float(cfg.model.threshold)] * 6,
            "preprocess": {"length": cfg.data.length, "window": cfg.data.window,
                           "hop": cfg.data.hop, "normalize": str(cfg.data.normalize),
                           "order_domain": bool(cfg.data.order_domain),
                           "samples_per_rev": int(cfg.data.samples_per_rev),
                           "scalars": settings.scalars(cfg.data),
                           "record_spectrum": settings.record_spectrum(cfg.data),
                           "healthy_reference": None if data["healthy_reference"] is None
                           else data["healthy_reference"].to_dict(),
                           "reference_channel": settings.reference_channel(cfg.data),
                           "reference_runs": settings.reference_runs(cfg.data)}}
    ckpt_dir = run_dir / "checkpoints"
    per_snr = tuple(f"{key}@{name}" for name in (data["val_snrs"] or {})
                    for key in ("val_loss", "val_exact_match", "val_macro_f1"))
    metrics = MetricsCSV(run_dir / "metrics.csv", keep_epochs=fitter.epoch, extra=per_snr)

    def on_epoch(f: Fitter, row: dict, improved: bool) -> None:
        metrics.append(row)
        payload = {**f.state_dict(), "config": config, "meta": meta}
        if improved:
            save_checkpoint(ckpt_dir / "best.pt", payload)
        save_checkpoint(ckpt_dir / "last.pt", payload)
        print(f"epoch {row['epoch']:3d}  train_loss {row['train_loss']:.4f}  val_loss "
              f"{row.get('val_loss', math.nan):.4f}  val_exact_match "
              f"{row.get('val_exact_match', math.nan):.3f}  val_macro_f1 "
              f"{row.get('val_macro_f1', math.nan):.3f}  {row['seconds']:.1f} s"
              f"{'  * best' if improved else ''}", flush=True)

    print(f"train: {len(splits['train'])} / {len(splits['val'])} / {len(splits['test'])} "
          f"records (train / val / test, by {cfg.data.split.by}), {len(data['train'])} "
          f"training inputs of {data['length']} samples, {model.n_params()} parameters, "
          f"on {device}", flush=True)
    start = time.perf_counter()
    val_loader = Replayed(_loader(data["val"], cfg, train=False, device=device))
    if data["val_snrs"] is not None:
        print(f"train: the checkpoint chosen on {trainer.monitor} averaged over validation at "
              f"{', '.join(data['val_snrs'])}", flush=True)
        val_loader = {name: Replayed(_loader(ds, cfg, train=False, device=device))
                      for name, ds in data["val_snrs"].items()}
    fitter.fit(_loader(data["train"], cfg, train=True, device=device), val_loader,
               on_epoch=on_epoch)
    seconds = time.perf_counter() - start
    if not (ckpt_dir / "best.pt").exists():
        raise FloatingPointError(f"no epoch gave a finite {trainer.monitor}: no best.pt")

    # -- the test split, once, with the checkpoint chosen on validation ------------------
    best = load_checkpoint(ckpt_dir / "best.pt")
    model.load_state_dict(best["model"])
    thresholds = np.full(6, float(cfg.model.threshold))
    if bool(cfg.model.get("tune_thresholds", False)):
        # Per kind, the F1-best threshold on the validation split (never the test's);
        # best.pt carries them, so a diagnoser loaded from it judges the same way.
        loader = val_loader if data["val_snrs"] is None else \
            _loader(data["val"], cfg, train=False, device=device)
        val = by_record(run_batches(model, loader, device=device, amp=fitter.amp,
                                    collect=True))
        thresholds = tuned_thresholds(val["diagnosis"].scores, val["kinds"])
        best["meta"] = {**best["meta"], "thresholds": thresholds.tolist()}
        save_checkpoint(ckpt_dir / "best.pt", best)
    out = run_batches(model, _loader(data["test"], cfg, train=False, device=device),
                      device=device, amp=fitter.amp, collect=True)
    agg = by_record(out, thresholds)
    scores = evaluate_records(agg)
    train_class = data["train"].labels()["class_id"]
    classes, counts = np.unique(train_class, return_counts=True)
    majority = int(classes[np.argmax(counts)])
    true_class = (agg["kinds"].astype(np.int64) << np.arange(6)).sum(axis=1)
    pred_class = agg["diagnosis"].class_id
    summary = {
        "metrics": scores,
        "chance": {"majority_class": majority,
                   "exact_match": float(np.mean(true_class == majority))},
        "n_records": {k: int(v.size) for k, v in splits.items()},
        "split_by": str(cfg.data.split.by), "test_loss": out["loss"],
        "best_epoch": best["best_epoch"], "monitor": str(trainer.monitor),
        "best_value": best["best"], "epochs_run": fitter.epoch,
        "stopped_early": fitter.stopped_early, "plateau_reached": fitter.plateau_reached,
        "train_seconds": seconds, "peak_memory_mib": _peak_memory_mib(),
        # the whole run's epochs, those before a resume included (metrics.csv's seconds)
        "epochs_seconds": float(sum(row["seconds"] for row in fitter.history)),
        "device": str(device), "n_params": model.n_params(), "input_length": data["length"],
        "thresholds": thresholds.tolist(), "run_dir": _shown_path(run_dir)}
    (run_dir / "test_metrics.json").write_text(json.dumps(_json_safe(summary), indent=2))
    d = agg["diagnosis"]
    np.savez(run_dir / "test_predictions.npz", record=agg["record"], scores=d.scores,
             kinds=d.kinds, contributions=d.contributions, kinds_true=agg["kinds"],
             contributions_true=agg["contributions"])
    from models.learned.run_figures import confusion_figure, curves_figure

    confusion_figure(true_class, pred_class, run_dir / "confusion.png")
    curves_figure(read_metrics(run_dir / "metrics.csv"), run_dir / "curves.png",
                  best["best_epoch"])
    print(f"test: exact match {scores['exact_match']:.3f} (chance "
          f"{summary['chance']['exact_match']:.3f}), macro-F1 {scores['macro_f1']:.3f}, "
          f"contribution MAE {scores['contribution_mae']:.3f}, best epoch "
          f"{best['best_epoch']} of {fitter.epoch}; outputs in {run_dir}", flush=True)
    return summary


def run(cfg, output_dir=None) -> int:
    """:func:`train` with errors as one line on stderr; the exit code."""
    try:
        train(cfg, output_dir)
    except (FileNotFoundError, ConfigError, ImportError) as err:
        print(f"train: {err}", file=sys.stderr)
        return EXIT_CONFIG
    except ValueError as err:  # e.g. a file of another schema version
        print(f"train: {err}", file=sys.stderr)
        return EXIT_CONFIG
    except KeyboardInterrupt:
        print("train: interrupted; continue with trainer.resume=<this run's directory>",
              file=sys.stderr)
        return EXIT_INTERRUPTED
    return 0


def _hydra_main(cfg) -> None:
    from hydra.core.hydra_config import HydraConfig

    code = run(cfg, HydraConfig.get().runtime.output_dir)
    if code:
        sys.exit(code)


def main() -> None:
    """Entry point of ``python train.py``: Hydra parses ``sys.argv``."""
    from sim.config_files import run_hydra_app

    run_hydra_app("train", "train", _hydra_main)


if __name__ == "__main__":
    main()
