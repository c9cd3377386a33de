"""The training loop of the 1D-CNN, shared by :class:`models.learned.cnn_diagnoser.CNNDiagnoser`
and ``train.py``.

- :func:`diagnosis_loss`, the objective: binary cross-entropy with logits on
  the presence of each kind (multi-label) plus ``contribution_weight`` times
  the mean squared error of the contributions, over the kinds truly present
  only (absent kinds, healthy records and records without contribution
  labels add nothing). Contributions come from the contribution head through
  :func:`models.learned.cnn1d.masked_shares`, a softmax over the present kinds: the
  true kinds in training, the kinds judged present at prediction, so a
  diagnosis's contributions are 0 where absent and sum to 1 over the present
  kinds by construction;
- :func:`run_batches`, one pass over a loader (a training epoch or an
  evaluation), and :class:`Fitter`, the epoch loop (validate, schedule, keep
  the best, stop early, resume exactly from :meth:`Fitter.state_dict`);
- the network's outputs made diagnoses: :func:`by_record` (a record's
  windows averaged), :func:`diagnosis_of`, :func:`tuned_thresholds`,
  :func:`evaluate_records`;
- what feeds the loop: :class:`EpochShuffle` (a seeded permutation per
  epoch), :class:`ArrayItems` (preprocessed inputs in memory, served like
  :class:`datasets.torch_dataset.IASDataset`'s items), :class:`LengthBatches`
  (batches of one input length), :func:`carve_validation` (a stratified
  validation split);
- devices, seeds and RNG states: :func:`resolve_device`,
  :func:`seed_everything`, :func:`rng_state`, :func:`set_rng_state`,
  :func:`deterministic`.

Checkpoints are written and read by :mod:`models.learned.checkpoint`.
"""

from __future__ import annotations

import copy
import math
import os
import random
import time
from contextlib import contextmanager

import numpy as np
import torch
import torch.nn.functional as F
import torch.utils.data

from datasets.labels import N_KINDS

from ..base import Diagnosis, best_threshold
from .cnn1d import masked_shares

EXTRA_INPUTS = ("scalars", "record_spectrum")
"""Items' entries a network reads beside the signal (keyword arguments of WDCNN.forward)."""
MONITORS = {"val_loss": "min", "val_bce": "min", "val_contribution": "min",
            "val_exact_match": "max", "val_macro_f1": "max", "train_loss": "min"}
"""Quantities an epoch can be judged by, and whether lower or higher is better."""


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
        # (m, L) or (m, 2, L) for inputs of one length, a list of (L,) or (2, L) arrays for
        # whole records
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
        signal = self.signals[i]
        item = {"signal": signal if signal.ndim == 2 else signal[None, :],  # (channels, L)
                "kinds": self.kinds[i],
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


class Replayed:
    """A loader whose batches are the same on every pass, read once and then served from
    memory: validation, whose crops are centred and whose noise is drawn from a stream
    fixed at epoch 0 (only the training loader gets :func:`_set_epoch`). Reading a
    record costs far more than the network's pass over it, so a validation pass then
    costs only the network; the batches are those a fresh pass would give, bit for bit.
    A replayed pass draws from torch's random generator what a fresh pass draws (its
    iterator's base seed), so that the training's random stream, and with it a resumed
    run, is the same as without the replay."""

    def __init__(self, loader):
        self.loader = loader
        self._batches = None

    def __iter__(self):
        if self._batches is None:
            self._batches = list(self.loader)
        else:  # as torch.utils.data's iterator draws its base seed when it is made
            torch.empty((), dtype=torch.int64).random_(generator=self.loader.generator)
        return iter(self._batches)

    def __len__(self) -> int:
        return len(self.loader)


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
                 threshold=0.5, joint=None) -> Diagnosis:
    """The diagnosis of per-record presence scores and contribution logits.

    A kind is present where its score exceeds the threshold (one, or one per
    kind), or, with ``joint`` (a fitted :class:`models.learned.joint.JointDecision`),
    where the compound class it decides from the six scores holds it; the
    contributions are the softmax of the logits over those kinds.
    """
    present = (scores > np.asarray(threshold, np.float64) if joint is None
               else joint.decide(scores))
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
    from ..metrics import evaluate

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

    Used by :meth:`models.learned.cnn_diagnoser.CNNDiagnoser.fit` (in memory) and by
    ``train.py`` (which writes the metrics and checkpoints in ``on_epoch``).
    :meth:`state_dict` holds everything needed to continue exactly: the network, optimizer,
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
    stop_at_lr : float or None
        The plateau criterion, with a ``ReduceLROnPlateau`` scheduler: stop once the
        learning rate has come down to this floor and ``plateau_patience`` epochs at it
        have not improved ``monitor`` (the schedule has nothing left to try), whatever
        ``max_epochs`` (then a cap) and ``patience`` (a backstop) allow.
    plateau_patience : int
        Epochs without improvement at the floor before the plateau criterion stops.
    """

    def __init__(self, model, optimizer, scheduler=None, *, device: torch.device,
                 amp: bool = True, contribution_weight: float = 1.0, threshold=0.5,
                 max_epochs: int = 30, patience: int | None = None, min_delta: float = 0.0,
                 monitor: str = "val_loss", grad_clip: float | None = None,
                 progress: bool = False, keep_best: bool = True,
                 stop_at_lr: float | None = None, plateau_patience: int = 1):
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
        if stop_at_lr is not None and not isinstance(
                scheduler, torch.optim.lr_scheduler.ReduceLROnPlateau):
            raise ValueError("stop_at_lr: accepted with a ReduceLROnPlateau scheduler "
                             "(optimizer.scheduler=plateau)")
        self.stop_at_lr, self.plateau_patience = stop_at_lr, int(plateau_patience)
        self.plateau_reached = False
        """Whether the plateau criterion (``stop_at_lr``) stopped the run."""
        self.floor_bad_epochs = 0
        """Epochs in a row run at the LR floor without improvement."""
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
        """The validation row of one loader; or, for a dict of loaders (the same records
        at several SNRs, ``{name: loader}``), each one's row with its name appended to
        every key (``val_loss@0dB``) and, under the plain keys the monitor reads, the
        mean over them: the checkpoint is then chosen across those SNRs."""
        if not isinstance(loader, dict):
            out = run_batches(self.model, loader, device=self.device, amp=self.amp,
                              contribution_weight=self.contribution_weight,
                              progress=self.progress, desc="val", collect=True)
            row = {"val_loss": out["loss"], "val_bce": out["bce"],
                   "val_contribution": out["contribution"]}
            row.update(evaluation_row(out, self.threshold))
            return row
        rows = {name: self.validate(one) for name, one in loader.items()}
        row = {f"{key}@{name}": value for name, r in rows.items() for key, value in r.items()}
        for key in next(iter(rows.values())):
            row[key] = float(np.mean([r[key] for r in rows.values()]))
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
            at_floor = self.stop_at_lr is not None and lr <= self.stop_at_lr * (1 + 1e-9)
            self.floor_bad_epochs = self.floor_bad_epochs + 1 if at_floor and not improved \
                else 0
            self.epoch = epoch + 1
            self.history.append(row)
            if self.patience is not None and self.bad_epochs >= self.patience:
                self.stopped_early = True
            if self.at_plateau():
                self.stopped_early = self.plateau_reached = True
            if on_epoch is not None:
                on_epoch(self, row, improved)
        return self

    def at_plateau(self) -> bool:
        """The plateau criterion: ``plateau_patience`` epochs in a row run at the learning
        rate's floor (``stop_at_lr``) without a better ``monitor``."""
        return self.stop_at_lr is not None and \
            self.floor_bad_epochs >= self.plateau_patience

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
                "floor_bad_epochs": self.floor_bad_epochs,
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
        self.floor_bad_epochs = int(state.get("floor_bad_epochs", 0))
        self.history = list(state["history"])
        set_rng_state(state["rng"])


# -- determinism, the validation split ----------------------------------------------------

@contextmanager
def deterministic(enabled: bool = True):
    """Within the block, deterministic algorithms when ``enabled``; the flag restored after."""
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
