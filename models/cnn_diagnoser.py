"""The 1D-CNN as a diagnoser, and the training loop that ``train.py`` shares.

:class:`CNNDiagnoser` has the face of every diagnoser (:mod:`models.base`):
``fit(records, labels)`` trains :class:`models.cnn1d.WDCNN` in memory on
:class:`~models.base.Records`, with a validation split carved from the
training records (stratified by compound class) for early stopping and the
choice of the best epoch; ``predict(records)`` returns a
:class:`~models.base.Diagnosis`. :meth:`CNNDiagnoser.from_checkpoint` loads
a network trained by ``train.py`` (or saved by :meth:`CNNDiagnoser.save`)
so that it can be benchmarked on Records like the baselines.

Preprocessing of a record, the same as :class:`datasets.torch_dataset.IASDataset`
does for an item (in this order): optional angular resampling
(``order_domain``; the record's own IAS is the angle reference, as an
encoder-derived IAS is, and the record is low-passed below the angle
sampling's Nyquist frequency first), a centre crop to ``length``, windows of ``window``
samples every ``hop``, and :func:`normalise` of each window on its own
samples; with ``scalars``, each input also carries its record's
:func:`~datasets.torch_dataset.record_scalars`, measured on the whole record
as given (noise included), and with ``record_spectrum`` the
:func:`~datasets.torch_dataset.record_log_spectrum` of the whole (resampled)
record, and with a ``healthy_reference`` beside it the record's residual
against the healthy gearbox at its operating condition
(:meth:`datasets.healthy_reference.HealthyReference.residual`). A record's
scores are the mean of its windows' scores.

The objective (:func:`diagnosis_loss`): binary cross-entropy with logits on
the presence of each kind (multi-label) plus ``contribution_weight`` times
the mean squared error of the contributions, over the kinds truly present
only (absent kinds, healthy records and records without contribution labels
add nothing). Contributions come from the contribution head through
:func:`models.cnn1d.masked_shares`, a softmax over the present kinds: the
true kinds in training, the kinds judged present at prediction, so a
diagnosis's contributions are 0 where absent and sum to 1 over the present
kinds by construction.
"""

from __future__ import annotations

import copy
import math
import os
import random
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F
import torch.utils.data

from datasets.labels import N_KINDS
from datasets.torch_dataset import (
    NORMALIZE,
    check_record_spectrum,
    check_scalars,
    normalise,
    record_log_spectrum,
    record_scalars,
)

from .base import Diagnosis, Records, best_threshold, check_criterion, check_labels
from .cnn1d import WDCNN, masked_shares, tied_to_length

CHECKPOINT_FORMAT = "planet-bearing-ias/cnn/1"
EXTRA_INPUTS = ("scalars", "record_spectrum")
"""Items' entries a network reads beside the signal (keyword arguments of WDCNN.forward)."""
MONITORS = {"val_loss": "min", "val_bce": "min", "val_contribution": "min",
            "val_exact_match": "max", "val_macro_f1": "max", "train_loss": "min"}
"""Quantities an epoch can be judged by, and whether lower or higher is better."""


# -- preprocessing ------------------------------------------------------------------------

def windows_of(n: int, window: int | None, hop: int | None) -> np.ndarray:
    """Start of each window of a segment of n samples (``[0]`` without windows)."""
    if window is None:
        return np.zeros(1, np.int64)
    return np.arange((n - window) // (hop or window) + 1, dtype=np.int64) * (hop or window)


# -- objective ----------------------------------------------------------------------------

def diagnosis_loss(presence_logits: torch.Tensor, contribution_logits: torch.Tensor,
                   kinds: torch.Tensor, contributions: torch.Tensor,
                   contribution_weight: float = 1.0):
    """(total, bce, contribution) losses of a batch (see the module docstring).

    ``contributions`` may hold NaN (datasets without contribution labels):
    those entries are masked out like absent kinds.
    """
    kinds = kinds.float()
    bce = F.binary_cross_entropy_with_logits(presence_logits.float(), kinds)
    present = kinds > 0.5
    shares = masked_shares(contribution_logits, present)
    target = torch.nan_to_num(contributions.float())
    mask = present & torch.isfinite(contributions)
    n = mask.sum()
    contrib = torch.where(mask, (shares - target) ** 2, torch.zeros_like(shares)).sum() \
        / n.clamp(min=1)
    return bce + contribution_weight * contrib, bce, contrib


# -- devices, seeds, RNG states -----------------------------------------------------------

def resolve_device(device: str | None = "auto") -> torch.device:
    """``"auto"`` (or None): CUDA when present, else the CPU; otherwise that device."""
    if device in (None, "auto"):
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    try:
        dev = torch.device(device)
    except (RuntimeError, TypeError):
        raise ValueError(f"device = {device!r}: accepted 'auto', 'cpu', 'cuda' or "
                         "'cuda:<n>'") from None
    if dev.type == "cuda" and not torch.cuda.is_available():
        raise ValueError(f"device = {device!r}: CUDA is not available here; accepted 'auto' "
                         "or 'cpu'")
    return dev


def seed_everything(seed: int, deterministic: bool = True,
                    device: torch.device | None = None) -> None:
    """Seed python, numpy and torch; with ``deterministic``, deterministic algorithms.

    On CUDA, determinism is asked for with ``warn_only`` (an op without a
    deterministic kernel warns instead of failing) and cuDNN autotuning off.
    """
    random.seed(seed)
    np.random.seed(seed % 2 ** 32)
    torch.manual_seed(seed)
    if deterministic:
        cuda = device is not None and device.type == "cuda"
        if cuda:
            os.environ.setdefault("CUBLAS_WORKSPACE_CONFIG", ":4096:8")
        torch.use_deterministic_algorithms(True, warn_only=cuda)
        torch.backends.cudnn.benchmark = False
        torch.backends.cudnn.deterministic = True


def rng_state() -> dict:
    """The python, numpy and torch (CPU, CUDA) RNG states, as checkpointable objects."""
    kind, keys, pos, has_gauss, gauss = np.random.get_state()
    state = {"python": random.getstate(),
             "numpy": [kind, torch.from_numpy(np.asarray(keys, np.int64)), int(pos),
                       int(has_gauss), float(gauss)],
             "torch": torch.get_rng_state()}
    if torch.cuda.is_available():
        state["cuda"] = torch.cuda.get_rng_state_all()
    return state


def set_rng_state(state: dict) -> None:
    """Restore what :func:`rng_state` saved (CUDA states only where CUDA is present)."""
    random.setstate(tuple(v if not isinstance(v, list) else tuple(v)
                          for v in state["python"]))
    kind, keys, pos, has_gauss, gauss = state["numpy"]
    np.random.set_state((kind, np.asarray(keys, np.int64).astype(np.uint32), pos, has_gauss,
                         gauss))
    torch.set_rng_state(state["torch"])
    if "cuda" in state and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(state["cuda"])


# -- data ---------------------------------------------------------------------------------

class EpochShuffle(torch.utils.data.Sampler):
    """A permutation per epoch, seeded by ``(seed, epoch)``: resumable without RNG state."""

    def __init__(self, n: int, seed: int = 0):
        self.n, self.seed, self.epoch = int(n), int(seed), 0

    def set_epoch(self, epoch: int) -> None:
        self.epoch = int(epoch)

    def __iter__(self):
        rng = np.random.default_rng(np.random.SeedSequence([self.seed, self.epoch]))
        return iter(rng.permutation(self.n).tolist())

    def __len__(self) -> int:
        return self.n


class ArrayItems(torch.utils.data.Dataset):
    """Preprocessed windows in memory, served like IASDataset's dict items."""

    def __init__(self, signals, kinds: np.ndarray, contributions: np.ndarray,
                 record: np.ndarray, extras: dict | None = None):
        # (m, L) for inputs of one length, a list of 1D arrays for whole records
        self.signals = torch.from_numpy(np.ascontiguousarray(signals, np.float32)) \
            if isinstance(signals, np.ndarray) else \
            [torch.from_numpy(np.ascontiguousarray(x, np.float32)) for x in signals]
        self.kinds = torch.from_numpy(np.asarray(kinds, np.float32))
        self.contributions = torch.from_numpy(np.asarray(contributions, np.float32))
        self.record = torch.from_numpy(np.asarray(record, np.int64))
        # (m, k) arrays of EXTRA_INPUTS, one row per item
        self.extras = {k: torch.from_numpy(np.ascontiguousarray(v, np.float32))
                       for k, v in (extras or {}).items()}

    def __len__(self) -> int:
        return len(self.signals)

    def __getitem__(self, i):
        item = {"signal": self.signals[i][None, :], "kinds": self.kinds[i],
                "contributions": self.contributions[i], "record": self.record[i]}
        item.update({k: v[i] for k, v in self.extras.items()})
        return item


class LengthBatches(torch.utils.data.Sampler):
    """Batches of at most ``batch_size`` items of one length each, lengths in first-seen order."""

    def __init__(self, lengths, batch_size: int):
        lengths = np.asarray(lengths, np.int64)
        _, first, inverse = np.unique(lengths, return_index=True, return_inverse=True)
        self.batches = [chunk.tolist()
                        for group in np.argsort(first, kind="stable")
                        for members in [np.flatnonzero(inverse == group)]
                        for chunk in np.array_split(members, -(-members.size // batch_size))]

    def __iter__(self):
        return iter(self.batches)

    def __len__(self) -> int:
        return len(self.batches)


def _set_epoch(loader, epoch: int) -> None:
    for obj in (getattr(loader, "sampler", None), getattr(loader, "dataset", None)):
        if hasattr(obj, "set_epoch"):
            obj.set_epoch(epoch)


# -- batches, predictions -----------------------------------------------------------------

def _progress(iterable, enabled: bool, desc: str):
    if not enabled:
        return iterable
    from tqdm.auto import tqdm

    return tqdm(iterable, desc=desc, leave=False, dynamic_ncols=True)


def run_batches(model, loader, *, device: torch.device, amp: bool = True,
                contribution_weight: float = 1.0, optimizer=None, scaler=None,
                grad_clip: float | None = None, progress: bool = False, desc: str = "",
                collect: bool = False) -> dict:
    """One pass over a loader: a training epoch with ``optimizer``, else an evaluation.

    Returns the mean ``loss``, ``bce`` and ``contribution`` losses (weighted by
    batch size) and, with ``collect``, per item ``presence_logits``,
    ``contribution_logits``, ``kinds``, ``contributions`` (the truth) and ``record``.
    """
    training = optimizer is not None
    model.train(training)
    use_amp = bool(amp) and device.type == "cuda"
    sums, n = np.zeros(3), 0
    out = {k: [] for k in ("presence_logits", "contribution_logits", "kinds", "contributions",
                           "record")}
    with torch.set_grad_enabled(training):
        for batch in _progress(loader, progress, desc):
            x = batch["signal"].to(device, non_blocking=True)
            kinds = batch["kinds"].to(device, non_blocking=True)
            contributions = batch["contributions"].to(device, non_blocking=True)
            extras = {k: batch[k].to(device, non_blocking=True) for k in EXTRA_INPUTS
                      if k in batch}
            with torch.autocast(device.type, dtype=torch.float16, enabled=use_amp):
                p_logit, c_logit = model(x, **extras)
            loss, bce, contrib = diagnosis_loss(p_logit, c_logit, kinds, contributions,
                                                contribution_weight)
            if training:
                if not torch.isfinite(loss):
                    raise FloatingPointError(f"the training loss is {loss.item()} (diverged): "
                                             "lower the learning rate")
                optimizer.zero_grad(set_to_none=True)
                if scaler is not None:
                    scaler.scale(loss).backward()
                    if grad_clip:
                        scaler.unscale_(optimizer)
                        torch.nn.utils.clip_grad_norm_(model.parameters(), grad_clip)
                    scaler.step(optimizer)
                    scaler.update()
                else:
                    loss.backward()
                    if grad_clip:
                        torch.nn.utils.clip_grad_norm_(model.parameters(), grad_clip)
                    optimizer.step()
            m = x.shape[0]
            sums += m * np.array([loss.item(), bce.item(), contrib.item()])
            n += m
            if collect:
                out["presence_logits"].append(p_logit.detach().float().cpu())
                out["contribution_logits"].append(c_logit.detach().float().cpu())
                out["kinds"].append(batch["kinds"])
                out["contributions"].append(batch["contributions"])
                out["record"].append(batch["record"])
    mean = sums / max(n, 1)
    result = {"loss": float(mean[0]), "bce": float(mean[1]), "contribution": float(mean[2]),
              "n": n}
    if collect:
        for k, v in out.items():
            result[k] = torch.cat(v).numpy() if v else np.zeros((0, N_KINDS))
    return result


def diagnosis_of(scores: np.ndarray, contribution_logits: np.ndarray,
                 threshold=0.5) -> Diagnosis:
    """The diagnosis of per-record presence scores and contribution logits.

    A kind is present where its score exceeds the threshold (one, or one per
    kind); the contributions are the softmax of the logits over those kinds.
    """
    present = scores > np.asarray(threshold, np.float64)
    shares = masked_shares(torch.from_numpy(np.asarray(contribution_logits, np.float64)),
                           torch.from_numpy(present)).numpy()
    return Diagnosis(kinds=present, scores=scores, contributions=shares)


def tuned_thresholds(scores: np.ndarray, kinds: np.ndarray, criterion: str = "f1") -> np.ndarray:
    """Per kind, the F1-best (or accuracy-best) presence threshold
    (:func:`models.base.best_threshold`)."""
    return np.array([best_threshold(scores[:, k], kinds[:, k], criterion)
                     for k in range(N_KINDS)])


def by_record(collected: dict, threshold=0.5) -> dict:
    """Aggregate item outputs of :func:`run_batches` per record (windows averaged).

    Returns ``record`` (ids in order of first appearance), ``diagnosis``
    (:class:`Diagnosis`), ``contribution_logits`` (the windows' mean), ``kinds``
    and ``contributions`` (the truth).
    """
    record = np.asarray(collected["record"], np.int64)
    ids, first, inverse = np.unique(record, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")  # first-appearance order
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    slot = rank[inverse]
    count = np.bincount(slot, minlength=ids.size)[:, None]

    def mean(a):
        a = np.asarray(a, np.float64)
        s = np.zeros((ids.size, a.shape[1]))
        np.add.at(s, slot, a)
        return s / count

    scores = mean(1.0 / (1.0 + np.exp(-np.asarray(collected["presence_logits"], np.float64))))
    logits = mean(collected["contribution_logits"])
    truth_rows = first[order]
    return {"record": ids[order], "contribution_logits": logits,
            "diagnosis": diagnosis_of(scores, logits, threshold),
            "kinds": np.asarray(collected["kinds"])[truth_rows].astype(bool),
            "contributions": np.asarray(collected["contributions"], np.float64)[truth_rows]}


def evaluate_records(agg: dict) -> dict:
    """:func:`models.metrics.evaluate` of :func:`by_record` output.

    Records without contribution labels (NaN: ``contributions: false``
    datasets) are left out of the contribution MAEs, NaN when no record has them.
    """
    from .metrics import evaluate

    return evaluate(agg["diagnosis"], agg["kinds"], agg["contributions"])


def evaluation_row(collected: dict, threshold=0.5, prefix: str = "val_") -> dict:
    """Record-level exact match, macro-F1 and contribution MAE of collected outputs."""
    agg = by_record(collected, threshold)
    if not agg["record"].size:
        return {}
    scores = evaluate_records(agg)
    return {f"{prefix}exact_match": scores["exact_match"],
            f"{prefix}macro_f1": scores["macro_f1"],
            f"{prefix}contribution_mae": scores["contribution_mae"]}


# -- the epoch loop -----------------------------------------------------------------------

class Fitter:
    """The epoch loop: train, validate, schedule, keep the best, stop early.

    Used by :meth:`CNNDiagnoser.fit` (in memory) and by ``train.py`` (which
    writes the metrics and checkpoints in ``on_epoch``). :meth:`state_dict`
    holds everything needed to continue exactly: the network, optimizer,
    scheduler and gradient scaler, the epoch, the best value so far, the
    early-stopping count, the history and the RNG states.

    Parameters
    ----------
    model, optimizer, scheduler
        The network, its optimizer and an optional LR scheduler (stepped each
        epoch; ``ReduceLROnPlateau`` with the monitored value).
    device : torch.device
    amp : bool
        Mixed precision (float16 autocast and a gradient scaler) on CUDA.
    max_epochs : int
    patience : int or None
        Stop after this many epochs without improvement of ``monitor``.
    min_delta : float
        Smallest change that counts as an improvement.
    monitor : str
        One of :data:`MONITORS` (validation quantities need a val loader).
    """

    def __init__(self, model, optimizer, scheduler=None, *, device: torch.device,
                 amp: bool = True, contribution_weight: float = 1.0, threshold=0.5,
                 max_epochs: int = 30, patience: int | None = None, min_delta: float = 0.0,
                 monitor: str = "val_loss", grad_clip: float | None = None,
                 progress: bool = False, keep_best: bool = True):
        if monitor not in MONITORS:
            raise ValueError(f"monitor = {monitor!r}: accepted one of {sorted(MONITORS)}")
        if isinstance(max_epochs, bool) or not isinstance(max_epochs, int) or max_epochs < 1:
            raise ValueError(f"max_epochs = {max_epochs!r}: accepted an integer >= 1")
        if patience is not None and (isinstance(patience, bool) or not isinstance(
                patience, int) or patience < 1):
            raise ValueError(f"patience = {patience!r}: accepted an integer >= 1 or null")
        self.model, self.optimizer, self.scheduler = model, optimizer, scheduler
        self.device, self.amp = device, bool(amp) and device.type == "cuda"
        self.scaler = torch.amp.GradScaler("cuda") if self.amp else None
        self.contribution_weight, self.threshold = float(contribution_weight), threshold
        self.max_epochs, self.patience, self.min_delta = max_epochs, patience, float(min_delta)
        self.monitor, self.mode = monitor, MONITORS[monitor]
        self.grad_clip, self.progress, self.keep_best = grad_clip, bool(progress), keep_best
        self.epoch = 0
        """The next epoch to run (epochs done so far)."""
        self.best: float | None = None
        self.best_epoch: int | None = None
        self.bad_epochs = 0
        self.stopped_early = False
        self.history: list[dict] = []
        self.best_state: dict | None = None

    @property
    def finished(self) -> bool:
        return self.stopped_early or self.epoch >= self.max_epochs

    def _improved(self, value: float) -> bool:
        if value is None or not math.isfinite(value):
            return False
        if self.best is None:
            return True
        if self.mode == "min":
            return value < self.best - self.min_delta
        return value > self.best + self.min_delta

    def validate(self, loader) -> dict:
        out = run_batches(self.model, loader, device=self.device, amp=self.amp,
                          contribution_weight=self.contribution_weight,
                          progress=self.progress, desc="val", collect=True)
        row = {"val_loss": out["loss"], "val_bce": out["bce"],
               "val_contribution": out["contribution"]}
        row.update(evaluation_row(out, self.threshold))
        return row

    def fit(self, train_loader, val_loader=None, on_epoch=None) -> Fitter:
        """Run epochs ``self.epoch .. max_epochs - 1`` (or until early stopping).

        ``on_epoch(fitter, row, improved)`` is called after each epoch, once
        the state (``epoch``, ``best``, ``history``) includes it.
        """
        if val_loader is None and self.monitor != "train_loss":
            raise ValueError(f"monitor = {self.monitor!r} needs a validation split")
        while not self.finished:
            epoch = self.epoch
            _set_epoch(train_loader, epoch)
            start = time.perf_counter()
            lr = float(self.optimizer.param_groups[0]["lr"])
            train = run_batches(self.model, train_loader, device=self.device, amp=self.amp,
                                contribution_weight=self.contribution_weight,
                                optimizer=self.optimizer, scaler=self.scaler,
                                grad_clip=self.grad_clip, progress=self.progress,
                                desc=f"epoch {epoch + 1}/{self.max_epochs}")
            row = {"epoch": epoch + 1, "train_loss": train["loss"], "train_bce": train["bce"],
                   "train_contribution": train["contribution"], "lr": lr}
            if val_loader is not None:
                row.update(self.validate(val_loader))
            row["seconds"] = time.perf_counter() - start
            value = row.get(self.monitor)
            if self.scheduler is not None:
                if isinstance(self.scheduler, torch.optim.lr_scheduler.ReduceLROnPlateau):
                    self.scheduler.step(value)
                else:
                    self.scheduler.step()
            improved = self._improved(value)
            if improved:
                self.best, self.best_epoch, self.bad_epochs = float(value), epoch + 1, 0
                if self.keep_best:
                    self.best_state = copy.deepcopy(self.model.state_dict())
            else:
                self.bad_epochs += 1
            self.epoch = epoch + 1
            self.history.append(row)
            if self.patience is not None and self.bad_epochs >= self.patience:
                self.stopped_early = True
            if on_epoch is not None:
                on_epoch(self, row, improved)
        return self

    def restore_best(self) -> None:
        """Load the best epoch's weights (kept in memory with ``keep_best``)."""
        if self.best_state is not None:
            self.model.load_state_dict(self.best_state)

    def state_dict(self) -> dict:
        return {"model": self.model.state_dict(), "optimizer": self.optimizer.state_dict(),
                "scheduler": None if self.scheduler is None else self.scheduler.state_dict(),
                "scaler": None if self.scaler is None else self.scaler.state_dict(),
                "epoch": self.epoch, "best": self.best, "best_epoch": self.best_epoch,
                "bad_epochs": self.bad_epochs, "stopped_early": self.stopped_early,
                "monitor": self.monitor, "history": list(self.history), "rng": rng_state()}

    def load_state_dict(self, state: dict) -> None:
        self.model.load_state_dict(state["model"])
        self.optimizer.load_state_dict(state["optimizer"])
        if self.scheduler is not None and state.get("scheduler") is not None:
            self.scheduler.load_state_dict(state["scheduler"])
        if self.scaler is not None and state.get("scaler") is not None:
            self.scaler.load_state_dict(state["scaler"])
        self.epoch, self.best, self.best_epoch = state["epoch"], state["best"], \
            state["best_epoch"]
        self.bad_epochs, self.stopped_early = state["bad_epochs"], state["stopped_early"]
        self.history = list(state["history"])
        set_rng_state(state["rng"])


# -- checkpoints --------------------------------------------------------------------------

def save_checkpoint(path, payload: dict) -> Path:
    """Write a checkpoint atomically (a temporary file renamed onto ``path``)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    torch.save({"format": CHECKPOINT_FORMAT, **payload}, tmp)
    os.replace(tmp, path)
    return path


def load_checkpoint(path) -> dict:
    """Read a checkpoint of this module (tensors to the CPU; no code is unpickled).

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist (the message names it).
    ValueError
        If the file is not a checkpoint of this format.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"checkpoint {path} does not exist")
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # a truncated or foreign file
        raise ValueError(f"{path} cannot be read as a checkpoint: {err}") from None
    if not isinstance(state, dict) or state.get("format") != CHECKPOINT_FORMAT:
        found = state.get("format") if isinstance(state, dict) else type(state).__name__
        raise ValueError(f"{path} is not a CNN checkpoint of format {CHECKPOINT_FORMAT!r} "
                         f"(found {found!r})")
    return state


@contextmanager
def _deterministic(enabled: bool):
    previous = torch.are_deterministic_algorithms_enabled()
    if enabled:
        torch.use_deterministic_algorithms(True)
    try:
        yield
    finally:
        torch.use_deterministic_algorithms(previous)


def carve_validation(class_id, fraction: float, seed: int = 0):
    """(train, val) row indices, stratified by class; every class keeps a training row.

    Each class gives ``floor(fraction n_c)`` rows to validation (at most
    ``n_c - 1``); validation is then topped up to ``round(fraction n)`` from
    classes with rows to spare, at random.
    """
    class_id = np.asarray(class_id)
    n = class_id.size
    if not 0.0 <= fraction < 1.0:
        raise ValueError(f"val_fraction = {fraction!r}: accepted 0 <= val_fraction < 1")
    rng = np.random.default_rng(np.random.SeedSequence([seed, 1]))
    val, spare = [], []
    for c in np.unique(class_id):
        members = rng.permutation(np.flatnonzero(class_id == c))
        k = min(int(math.floor(fraction * members.size)), members.size - 1)
        val.extend(members[:k])
        spare.extend(members[k:-1])  # the last member always trains
    need = min(int(round(fraction * n)) - len(val), len(spare))
    if need > 0:
        val.extend(rng.choice(np.asarray(spare), need, replace=False))
    val = np.sort(np.asarray(val, np.int64))
    train = np.setdiff1d(np.arange(n), val)
    return train, val


# -- the diagnoser ------------------------------------------------------------------------

EXTRA_INPUT_DEFAULTS = {"n_scalars": 0, "record_spectrum_bins": 0, "record_spectrum_inputs": 1}
"""WDCNN's defaults of the sizes :func:`extra_input_sizes` sets (what older checkpoints imply)."""


def extra_input_sizes(scalars=(), record_spectrum: dict | None = None,
                      healthy_reference: bool = False) -> dict:
    """The WDCNN keyword arguments that follow what it reads beside the signal.

    ``n_scalars``: the number of ``scalars``; ``record_spectrum_bins``: the
    bins of ``record_spectrum`` (0 without one); ``record_spectrum_inputs``:
    2 with a ``healthy_reference`` (which needs ``record_spectrum``), else 1.
    """
    spec = check_record_spectrum(record_spectrum)
    if healthy_reference and spec is None:
        raise ValueError("healthy_reference needs record_spectrum: accepted a "
                         "healthy_reference only with a record_spectrum")
    return {"n_scalars": len(check_scalars(scalars)),
            "record_spectrum_bins": spec["bins"] if spec else 0,
            "record_spectrum_inputs": 2 if healthy_reference else 1}


def _rows(extras: dict, owner: np.ndarray) -> dict:
    """Each record's extra inputs repeated for its items (``owner``: the record of each)."""
    return {k: v[owner] for k, v in extras.items()}


class CNNDiagnoser:
    """The 1D-CNN (WDCNN-style) diagnoser, with the face of :mod:`models.base`.

    Parameters
    ----------
    length : int, optional
        Centre-crop each record (or its order-domain resampling) to this many
        samples; the whole record when None (with ``order_domain`` and no
        ``window``, the shortest record of the call).
    window, hop : int, optional
        Cut the (cropped) record into windows of ``window`` samples every
        ``hop`` (``window`` when None); one input per record without. With
        ``length=None`` every record gives all the windows its own length
        holds (in the order domain, faster records more), and a record's
        scores are the mean over its windows.
    whole : bool
        Predict on each record whole: one input per record at its own length
        (cut to :meth:`WDCNN.used_length`, centred), batched by length. For a
        network that takes any input length (a spectral branch with
        ``spectrum_segment``, or none); training still needs one length, so
        :meth:`fit` crops as ``length`` says. Not with ``window``.
    normalize : {"none", "standardize", "nominal"}
        :func:`normalise` of each input, as IASDataset's ``normalize``.
    order_domain : bool
        Resample each record to ``samples_per_rev`` samples per carrier
        revolution first (:func:`sim.analysis.angular_resample` with the
        record itself as the speed).
    samples_per_rev : int
    scalars : sequence of str
        Names of :data:`datasets.torch_dataset.SCALARS` the network reads
        beside each input (its ``n_scalars``); ``load_torque`` needs
        ``Records.operating``.
    record_spectrum : dict, optional
        ``nfft``, ``bins``, ``floor_db`` of the whole record's log spectrum the
        network reads beside each input (its ``record_spectrum_bins``).
    healthy_reference : HealthyReference or dict, optional
        With ``record_spectrum``, the healthy gearbox's spectrum at each
        operating condition (:class:`datasets.healthy_reference.HealthyReference`
        or its ``to_dict()``); each record's residual against it is read as a
        second row of the record spectrum. Needs ``Records.operating``.
    net : dict, optional
        Keyword arguments of :class:`models.cnn1d.WDCNN` (``n_scalars`` and
        ``record_spectrum_bins`` follow ``scalars`` and ``record_spectrum``).
    epochs, batch_size, lr, weight_decay : training settings (AdamW, cosine schedule).
    contribution_weight : float
        Weight of the contribution loss (see the module docstring).
    val_fraction : float
        Share of the training records held out (stratified by class) to
        choose the best epoch and stop early; 0 trains all epochs on all.
    patience : int, optional
        Early-stopping patience [epochs] on the validation loss.
    threshold : float or "val"
        Presence threshold on the sigmoid scores; ``"val"``: per kind, the
        F1-best threshold on the validation split (0.5 without one).
    seed : int
        Seeds the network's initialisation, shuffling, dropout and the split.
    device : str
        ``"auto"`` (CUDA when present), ``"cpu"`` or ``"cuda"``.
    amp : bool
        Mixed precision on CUDA.
    """

    def __init__(self, *, length: int | None = None, window: int | None = None,
                 hop: int | None = None, whole: bool = False, normalize: str = "standardize",
                 order_domain: bool = False, samples_per_rev: int = 1024,
                 scalars=(), record_spectrum: dict | None = None,
                 healthy_reference=None, net: dict | None = None, epochs: int = 30,
                 batch_size: int = 32,
                 lr: float = 1e-3, weight_decay: float = 1e-4,
                 contribution_weight: float = 1.0, val_fraction: float = 0.2,
                 patience: int | None = 8, threshold=0.5, seed: int = 0,
                 device: str = "auto", amp: bool = True, progress: bool = False):
        self.length = length
        self.window = window
        self.hop = hop
        self.whole = whole
        self.normalize = normalize
        self.order_domain = order_domain
        self.samples_per_rev = samples_per_rev
        self.scalars = scalars
        self.record_spectrum = record_spectrum
        self.healthy_reference = healthy_reference
        self.net = net
        self.epochs = epochs
        self.batch_size = batch_size
        self.lr = lr
        self.weight_decay = weight_decay
        self.contribution_weight = contribution_weight
        self.val_fraction = val_fraction
        self.patience = patience
        self.threshold = threshold
        self.seed = seed
        self.device = device
        self.amp = amp
        self.progress = progress

    # -- preprocessing --------------------------------------------------------------------

    def _length_name(self) -> str:
        if self.window is not None:
            return "window"
        return "length" if self.length is not None else "the records' length (length=None)"

    def _signals(self, records: Records) -> list[np.ndarray]:
        if self.normalize not in NORMALIZE:
            raise ValueError(f"normalize = {self.normalize!r}: accepted one of {NORMALIZE}")
        signals = list(records.signals)
        if self.order_domain:
            from sim.analysis import angular_resample

            signals = [angular_resample(x, x, records.fs, self.samples_per_rev)[1]
                       for x in signals]
        return signals

    def extra_inputs(self, records: Records, signals: list[np.ndarray] | None = None) -> dict:
        """What the network reads beside each record's signal: (n, k) arrays by name.

        ``signals``: the records as :meth:`_signals` gives them, when already made.
        """
        out = {}
        if check_scalars(self.scalars):
            out["scalars"] = self.record_scalars(records)
        spec = check_record_spectrum(self.record_spectrum)
        reference = self.reference()
        if reference is not None:
            if records.operating is None:
                raise ValueError("healthy_reference: the records' operating conditions are "
                                 "needed (Records.operating is None)")
            for speed, load in np.unique(records.operating, axis=0):
                reference.at(speed, load)  # every condition known, before any work
        if spec:
            signals = self._signals(records) if signals is None else signals
            out["record_spectrum"] = np.stack(
                [record_log_spectrum(x, **spec) for x in signals] if reference is None
                else [reference.rows(x, *condition)
                      for x, condition in zip(signals, records.operating, strict=True)])
        return out

    def reference(self):
        """The ``healthy_reference`` as a HealthyReference (None without one), checked
        against the preprocessing."""
        if self.healthy_reference is None:
            return None
        from datasets.healthy_reference import HealthyReference

        reference = HealthyReference.from_dict(self.healthy_reference)
        reference.check_matches(self.record_spectrum, self.order_domain, self.samples_per_rev)
        return reference

    def record_scalars(self, records: Records) -> np.ndarray:
        """The ``scalars`` of each record, (n, len(scalars)) float32 (see the module docstring)."""
        names = check_scalars(self.scalars)
        if "load_torque" in names and records.operating is None:
            raise ValueError(f"scalars = {list(names)}: 'load_torque' needs the records' "
                             "operating conditions (Records.operating is None)")
        load = records.operating[:, 1] if records.operating is not None \
            else np.full(len(records), np.nan)
        rows = [record_scalars(x, names, t)
                for x, t in zip(records.signals, load, strict=True)]
        return np.array(rows, np.float32).reshape(len(records), len(names))

    def whole_records(self, records: Records, signals: list[np.ndarray] | None = None
                      ) -> list[np.ndarray]:
        """Each record whole as the fitted network reads it (``whole``): 1D float32 arrays.

        ``signals``: the records as :meth:`_signals` gives them, when already made.
        """
        self._check_fitted()
        if self.window is not None:
            raise ValueError(f"whole = True with window = {self.window}: accepted one of them")
        if self.model_.fixed_length is not None:
            raise ValueError("whole = True: this network takes inputs of exactly "
                             f"{self.model_.fixed_length} samples only (its spectral branch "
                             "has no spectrum_segment)")
        items = []
        for x in self._signals(records) if signals is None else signals:
            n = self.model_.used_length(x.size)
            self.model_.check_length(n, "a record's length (whole=True)")
            items.append(normalise(x[(x.size - n) // 2:][:n], self.normalize)
                         .astype(np.float32))
        return items

    def preprocess(self, records: Records, signals: list[np.ndarray] | None = None
                   ) -> tuple[np.ndarray, np.ndarray]:
        """Network inputs of the records, (m, L) float32, and the record of each input.

        Inputs of one length, as :meth:`fit` trains on; see :meth:`whole_records`
        for the inputs of ``whole``. ``signals``: the records as :meth:`_signals`
        gives them, when already made.
        """
        signals = self._signals(records) if signals is None else signals
        shortest = min(x.size for x in signals)
        length = self.length if self.length is not None else shortest
        if length > shortest:
            unit = "angle samples" if self.order_domain else "samples"
            raise ValueError(f"length = {length}: accepted 1 <= length <= {shortest} "
                             f"({unit} of the shortest record)")
        if self.window is not None and not 1 <= self.window <= length:
            raise ValueError(f"window = {self.window}: accepted 1 <= window <= {length}")
        if self.hop is not None and self.hop < 1:
            raise ValueError(f"hop = {self.hop}: accepted an integer >= 1")
        width = self.window if self.window is not None else length
        whole = self.window is not None and self.length is None
        items, owner = [], []
        for i, x in enumerate(signals):
            if not whole:
                x = x[(x.size - length) // 2:][:length]  # the centre, as IASDataset's crop
            for s in windows_of(x.size, self.window, self.hop):
                items.append(normalise(x[s:s + width], self.normalize))
                owner.append(i)
        return np.asarray(items, np.float32), np.asarray(owner, np.int64)

    # -- fit / predict --------------------------------------------------------------------

    def _net_kwargs(self, input_length: int) -> dict:
        return {**tied_to_length(self.net, input_length),
                **extra_input_sizes(self.scalars, self.record_spectrum,
                                    self.healthy_reference is not None)}

    def _build(self, input_length: int) -> WDCNN:
        net = WDCNN(**self._net_kwargs(input_length))
        net.check_length(int(input_length), self._length_name())
        return net

    def _loader(self, items: ArrayItems, shuffle: bool, device) -> torch.utils.data.DataLoader:
        return torch.utils.data.DataLoader(
            items, batch_size=self.batch_size,
            sampler=EpochShuffle(len(items), self.seed) if shuffle else None,
            pin_memory=device.type == "cuda")

    def fit(self, records: Records, labels: dict, validation=None) -> CNNDiagnoser:
        """Train on a training split (see the class docstring).

        Parameters
        ----------
        records : Records
        labels : dict
            ``kinds`` (n, 6) multi-hot and optionally ``contributions`` (n, 6)
            (NaN or missing: the contribution loss is masked out).
        validation : (Records, dict), optional
            An explicit validation split instead of carving ``val_fraction``.
        """
        kinds, _ = check_labels(records, labels)
        self.reference()  # a bad reference is refused before any work
        contributions = np.asarray(labels["contributions"], np.float64) \
            if labels.get("contributions") is not None else np.full(kinds.shape, np.nan)
        tune = isinstance(self.threshold, str)
        if tune and self.threshold != "val":
            raise ValueError(f"threshold = {self.threshold!r}: accepted a number in (0, 1), "
                             "six of them, or 'val'")
        fixed = np.broadcast_to(np.asarray(0.5 if tune else self.threshold, np.float64),
                                (N_KINDS,)).copy()
        device = resolve_device(self.device)
        class_id = (kinds.astype(np.int64) << np.arange(N_KINDS)).sum(axis=1)
        if validation is not None:
            val_records, val_labels = validation
            val_kinds, _ = check_labels(val_records, val_labels)
            val_contrib = np.asarray(val_labels["contributions"], np.float64) \
                if val_labels.get("contributions") is not None \
                else np.full(val_kinds.shape, np.nan)
            train_rows = np.arange(len(records))
        else:
            train_rows, val_rows = carve_validation(class_id, self.val_fraction, self.seed)
            val_records = records.subset(val_rows) if val_rows.size else None
            val_kinds, val_contrib = kinds[val_rows], contributions[val_rows]
        train_records = records.subset(train_rows)
        signals = self._signals(train_records)
        x, owner = self.preprocess(train_records, signals)
        train_items = ArrayItems(x, kinds[train_rows][owner],
                                 contributions[train_rows][owner], owner,
                                 _rows(self.extra_inputs(train_records, signals), owner))
        val_items = None
        if val_records is not None and len(val_records):
            signals = self._signals(val_records)
            xv, owner_v = self.preprocess(val_records, signals)
            val_items = ArrayItems(xv, val_kinds[owner_v], val_contrib[owner_v], owner_v,
                                   _rows(self.extra_inputs(val_records, signals), owner_v))

        cuda_ids = [device.index or 0] if device.type == "cuda" else []
        with torch.random.fork_rng(devices=cuda_ids), _deterministic(device.type == "cpu"):
            torch.manual_seed(self.seed)
            model = self._build(x.shape[1]).to(device)
            optimizer = torch.optim.AdamW(model.parameters(), lr=self.lr,
                                          weight_decay=self.weight_decay)
            scheduler = torch.optim.lr_scheduler.CosineAnnealingLR(optimizer,
                                                                   T_max=self.epochs)
            fitter = Fitter(model, optimizer, scheduler, device=device, amp=self.amp,
                            contribution_weight=self.contribution_weight,
                            threshold=fixed,
                            max_epochs=self.epochs,
                            patience=self.patience if val_items is not None else None,
                            monitor="val_loss" if val_items is not None else "train_loss",
                            progress=self.progress)
            fitter.fit(self._loader(train_items, True, device),
                       None if val_items is None else self._loader(val_items, False, device))
            fitter.restore_best()
        model.eval()
        self.model_, self.device_ = model, device
        self.history_, self.best_epoch_ = fitter.history, fitter.best_epoch
        self.input_length_, self.fs_ = int(x.shape[1]), float(records.fs)
        self.thresholds_ = fixed
        if tune and val_items is not None:
            out = run_batches(model, self._loader(val_items, False, device), device=device,
                              amp=self.amp, collect=True)
            self.thresholds_ = tuned_thresholds(by_record(out)["diagnosis"].scores, val_kinds)
        return self

    def _check_fitted(self) -> None:
        if not hasattr(self, "model_"):
            raise RuntimeError("this CNNDiagnoser is not fitted: call fit() or load one with "
                               "CNNDiagnoser.from_checkpoint()")

    def predict(self, records: Records) -> Diagnosis:
        """The diagnosis of each record: scores, kinds present, contributions."""
        return diagnosis_of(*self.record_outputs(records), self.thresholds_)

    def record_outputs(self, records: Records) -> tuple[np.ndarray, np.ndarray]:
        """Per record, in order: presence scores (n, 6) and contribution logits (n, 6).

        Means over a record's windows, before any threshold (:func:`diagnosis_of`
        makes the diagnosis of them).
        """
        self._check_fitted()
        if self.fs_ is not None and records.fs != self.fs_:
            raise ValueError(f"records at fs = {records.fs} Hz: this network was trained at "
                             f"{self.fs_} Hz")
        signals = self._signals(records)
        if self.whole:
            x = self.whole_records(records, signals)
            owner = np.arange(len(x))
            sampler = {"batch_sampler": LengthBatches([v.size for v in x], self.batch_size)}
        else:
            x, owner = self.preprocess(records, signals)
            self.model_.check_length(int(x.shape[1]), self._length_name())
            sampler = {"batch_size": self.batch_size}
        dummy = np.zeros((len(x), N_KINDS))
        extras = _rows(self.extra_inputs(records, signals), owner)
        loader = torch.utils.data.DataLoader(ArrayItems(x, dummy, dummy, owner, extras),
                                             **sampler,
                                             pin_memory=self.device_.type == "cuda")
        out = run_batches(self.model_, loader, device=self.device_, amp=self.amp, collect=True)
        agg = by_record(out)
        order = np.argsort(agg["record"])  # batches by length may reorder the records
        assert np.array_equal(agg["record"][order], np.arange(len(records)))
        return agg["diagnosis"].scores[order], agg["contribution_logits"][order]

    def tune_thresholds(self, records: Records, labels: dict,
                        criterion: str = "f1") -> CNNDiagnoser:
        """Re-tune the per-kind presence thresholds on a validation split, read as predict reads.

        :meth:`fit` (and ``train.py``) tune them on its validation inputs, one
        crop of ``length`` per record; a diagnoser set to read records
        otherwise (``whole``, windows) gives other scores (a long record read
        whole scores more confidently), so its thresholds should be tuned on
        those. Per kind, the F1-best threshold, or with ``criterion="accuracy"``
        the accuracy-best one (:func:`models.base.best_threshold`),
        on the scores :meth:`predict` gives these records. Use a validation
        split only, never the records it will be scored on.

        Parameters
        ----------
        records : Records
        labels : dict
            ``kinds`` (n, 6) multi-hot.
        criterion : {"f1", "accuracy"}
        """
        check_criterion(criterion)
        kinds, _ = check_labels(records, labels)
        self.thresholds_ = tuned_thresholds(self.record_outputs(records)[0], kinds, criterion)
        return self

    # -- persistence ----------------------------------------------------------------------

    def meta(self) -> dict:
        """What :meth:`from_checkpoint` needs besides the weights."""
        reference = self.reference()
        return {"net": self._net_kwargs(self.input_length_),
                "input_length": self.input_length_,
                "fs": self.fs_, "thresholds": [float(t) for t in self.thresholds_],
                "preprocess": {"length": self.length, "window": self.window, "hop": self.hop,
                               "whole": self.whole,
                               "normalize": self.normalize, "order_domain": self.order_domain,
                               "samples_per_rev": self.samples_per_rev,
                               "scalars": list(check_scalars(self.scalars)),
                               "record_spectrum": check_record_spectrum(self.record_spectrum),
                               "healthy_reference": None if reference is None
                               else reference.to_dict()}}

    def save(self, path) -> Path:
        """Save the fitted network with what predicting needs (a checkpoint file)."""
        self._check_fitted()
        return save_checkpoint(path, {"model": self.model_.state_dict(), "meta": self.meta()})

    @classmethod
    def from_checkpoint(cls, path, device: str = "auto") -> CNNDiagnoser:
        """A fitted diagnoser from a ``train.py`` checkpoint or a :meth:`save` file."""
        state = load_checkpoint(path)
        meta = state.get("meta")
        if not meta:
            raise ValueError(f"{path} holds no 'meta' (network and preprocessing settings)")
        out = cls(net=meta["net"], device=device, **meta["preprocess"])
        sizes = extra_input_sizes(out.scalars, out.record_spectrum,
                                  out.healthy_reference is not None)
        if any(meta["net"].get(k, EXTRA_INPUT_DEFAULTS[k]) != v for k, v in sizes.items()):
            raise ValueError(f"{path}: its network's n_scalars / record_spectrum_bins / "
                             "record_spectrum_inputs do not match its preprocessing's "
                             "scalars / record_spectrum / healthy_reference")
        out.device_ = resolve_device(device)
        out.model_ = WDCNN(**meta["net"]).to(out.device_)
        out.model_.load_state_dict(state["model"])
        out.model_.eval()
        out.input_length_, out.fs_ = meta["input_length"], meta.get("fs")
        out.thresholds_ = np.asarray(meta["thresholds"], np.float64)
        out.history_, out.best_epoch_ = state.get("history", []), state.get("best_epoch")
        return out
