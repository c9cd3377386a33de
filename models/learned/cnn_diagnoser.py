"""The 1D-CNN as a diagnoser: the fit / predict face of :mod:`models.base`.

:class:`CNNDiagnoser` has the face of every diagnoser: ``fit(records,
labels)`` trains :class:`models.learned.cnn1d.WDCNN` in memory on
:class:`~models.base.Records`, with a validation split carved from the
training records (stratified by compound class) for early stopping and the
choice of the best epoch, through the loop ``train.py`` runs too
(:mod:`models.learned.training`); ``predict(records)`` returns a
:class:`~models.base.Diagnosis`. :meth:`CNNDiagnoser.from_checkpoint` loads a
network trained by ``train.py`` (or saved by :meth:`CNNDiagnoser.save`,
:mod:`models.learned.checkpoint`) so that it can be benchmarked on Records like the
baselines.

Each record is read by :class:`datasets.preprocess.Preprocessor`, the path
:class:`datasets.torch_dataset.IASDataset` serves training and evaluation by,
with the diagnoser's settings: the ``scalars`` of the whole record as given
(noise included); optional angular resampling (``order_domain``; the record's
own IAS is the angle reference, as a deployed diagnoser's measured one is,
low-passed below the angle sampling's Nyquist frequency first); the
``record_spectrum`` of the whole (resampled) record, with a
``healthy_reference`` a second row, its residual against the healthy gearbox
at its operating condition; a centre crop to ``length``, windows of
``window`` samples every ``hop``, each normalized on its own samples. A
record's scores are the mean of its windows' scores (:func:`models.learned.training.by_record`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
import torch.utils.data

from datasets.features import check_record_spectrum, check_scalars
from datasets.labels import N_KINDS
from datasets.preprocess import Prepared, Preprocessor

from ..base import Diagnosis, Records, check_criterion, check_labels
from .checkpoint import load_checkpoint, save_checkpoint
from .cnn1d import WDCNN, tied_to_length
from .training import (
    ArrayItems,
    EpochShuffle,
    Fitter,
    LengthBatches,
    by_record,
    carve_validation,
    deterministic,
    diagnosis_of,
    resolve_device,
    run_batches,
    tuned_thresholds,
)

EXTRA_INPUT_DEFAULTS = {"n_scalars": 0, "record_spectrum_bins": 0, "record_spectrum_inputs": 1,
                        "in_channels": 1}
"""WDCNN's defaults of the sizes :func:`extra_input_sizes` sets (what older checkpoints imply)."""


def extra_input_sizes(scalars=(), record_spectrum: dict | None = None,
                      healthy_reference: bool = False, reference_channel: bool = False) -> dict:
    """The WDCNN keyword arguments that follow what it reads beside the signal.

    ``n_scalars``: the number of ``scalars``; ``record_spectrum_bins``: the
    bins of ``record_spectrum`` (0 without one); ``record_spectrum_inputs``:
    2 with a ``healthy_reference`` (which needs ``record_spectrum``), else 1;
    ``in_channels``: 2 with a ``reference_channel`` (the record's window and its
    reference's), else 1.
    """
    spec = check_record_spectrum(record_spectrum)
    if healthy_reference and spec is None:
        raise ValueError("healthy_reference needs record_spectrum: accepted a "
                         "healthy_reference only with a record_spectrum")
    return {"n_scalars": len(check_scalars(scalars)),
            "record_spectrum_bins": spec["bins"] if spec else 0,
            "record_spectrum_inputs": 2 if healthy_reference else 1,
            "in_channels": 2 if reference_channel else 1}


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
        :func:`datasets.features.normalize` of each input, as IASDataset's
        ``normalize``.
    order_domain : bool
        Resample each record to ``samples_per_rev`` samples per carrier
        revolution first (:func:`datasets.features.angle_domain`: the record
        itself is the angle reference).
    samples_per_rev : int
    scalars : sequence of str
        Names of :data:`datasets.features.SCALARS` the network reads
        beside each input (its ``n_scalars``); ``load_torque`` needs
        ``Records.operating``.
    record_spectrum : dict, optional
        ``nfft``, ``bins``, ``floor_db`` of the whole record's log spectrum the
        network reads beside each input (its ``record_spectrum_bins``).
    healthy_reference : HealthyReference, StoredReference or dict, optional
        With ``record_spectrum``, the healthy gearbox's spectrum at each
        operating condition (:class:`datasets.healthy_reference.HealthyReference`
        or its ``to_dict()``; needs ``Records.operating``), or each record's
        own healthy reference (:class:`~datasets.healthy_reference.StoredReference`;
        needs ``Records.references``); each record's residual against it is
        read as a second row of the record spectrum.
    reference_channel : bool
        With a StoredReference: each input a pair, the record's window and its
        reference's at the same place, so that the time and crop-spectrum branches read
        the reference too (the network's ``in_channels`` 2).
    reference_runs : int
        With a StoredReference: the residual row against the averaged spectrum of this
        many healthy runs of the record's unit at its condition (Records with (n, k,
        n_samples) references).
    net : dict, optional
        Keyword arguments of :class:`models.learned.cnn1d.WDCNN` (``n_scalars`` and
        ``record_spectrum_bins`` follow ``scalars`` and ``record_spectrum``).
    epochs, batch_size, lr, weight_decay : training settings (AdamW, cosine schedule).
    contribution_weight : float
        Weight of the contribution loss (:func:`models.learned.training.diagnosis_loss`).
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

    Attributes
    ----------
    joint_ : models.learned.joint.JointDecision or None
        Set after fitting, the compound set is decided jointly from the six scores
        instead of by ``thresholds_`` (``benchmarks/diagnosis.py --cnn-joint``).
    """

    joint_ = None

    def __init__(self, *, length: int | None = None, window: int | None = None,
                 hop: int | None = None, whole: bool = False, normalize: str = "standardize",
                 order_domain: bool = False, samples_per_rev: int = 1024,
                 scalars=(), record_spectrum: dict | None = None,
                 healthy_reference=None, reference_channel: bool = False,
                 reference_runs: int = 1, net: dict | None = None, epochs: int = 30,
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
        self.reference_channel = reference_channel
        self.reference_runs = reference_runs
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

    def preprocessor(self, fs: float, **changes) -> Preprocessor:
        """The :class:`~datasets.preprocess.Preprocessor` of these settings for records at
        ``fs`` [Hz] (a centre crop), with ``changes``.

        ``hop`` counts only with a ``window`` (as when a benchmark reads a windowed
        network's records whole).
        """
        settings = {"fs": fs, "order_domain": self.order_domain,
                    "samples_per_rev": self.samples_per_rev, "length": self.length,
                    "crop": "center", "window": self.window,
                    "hop": self.hop if self.window is not None else None,
                    "normalize": self.normalize, "scalars": self.scalars,
                    "record_spectrum": self.record_spectrum,
                    "healthy_reference": self.healthy_reference,
                    "reference_channel": self.reference_channel,
                    "reference_runs": self.reference_runs, **changes}
        return Preprocessor(**settings)

    def prepare(self, records: Records) -> list[Prepared]:
        """Each record as :meth:`datasets.preprocess.Preprocessor.record` prepares it: the
        whole record in the inputs' domain, and what the network reads beside it."""
        pre = self.preprocessor(records.fs)  # the settings checked, before any work
        pre.check_conditions(records.operating)
        if pre.stored_reference and records.references is None:
            raise ValueError("this network reads each record against its own healthy "
                             "reference: accepted Records(..., references=...), the records' "
                             "healthy runs at their conditions")
        if pre.stored_reference and (records.references.ndim == 3) != (pre.reference_runs > 1):
            raise ValueError(
                f"this network averages {pre.reference_runs} healthy run(s) a record: "
                f"accepted Records whose references have shape "
                + (f"(n, {pre.reference_runs}, n_samples) (Records.from_arrays(arrays, rows, "
                   f"runs={pre.reference_runs}))" if pre.reference_runs > 1
                   else "(n, n_samples)") + f", not {records.references.shape}")
        operating = records.operating if records.operating is not None \
            else [None] * len(records)
        references = records.references if pre.stored_reference else [None] * len(records)
        return [pre.record(x, condition, reference=reference)
                for x, condition, reference in zip(records.signals, operating, references,
                                                   strict=True)]

    def extra_inputs(self, records: Records, prepared: list[Prepared] | None = None) -> dict:
        """What the network reads beside each record's signal: (n, ...) arrays by name.

        ``prepared``: the records as :meth:`prepare` gives them, when already made.
        """
        prepared = self.prepare(records) if prepared is None else prepared
        names = prepared[0].extras if prepared else {}
        return {k: np.stack([p.extras[k] for p in prepared]) for k in names}

    def reference(self):
        """The ``healthy_reference`` as a HealthyReference (None without one), checked
        against the preprocessing."""
        if self.healthy_reference is None:
            return None
        from datasets.healthy_reference import reference_from_dict

        reference = reference_from_dict(self.healthy_reference)
        reference.check_matches(self.record_spectrum, self.order_domain, self.samples_per_rev)
        return reference

    def whole_records(self, records: Records, prepared: list[Prepared] | None = None
                      ) -> list[np.ndarray]:
        """Each record whole as the fitted network reads it (``whole``): 1D float32 arrays.

        ``prepared``: the records as :meth:`prepare` gives them, when already made.
        """
        self._check_fitted()
        if self.window is not None:
            raise ValueError(f"whole = True with window = {self.window}: accepted one of them")
        if self.model_.fixed_length is not None:
            raise ValueError("whole = True: this network takes inputs of exactly "
                             f"{self.model_.fixed_length} samples only (its spectral branch "
                             "has no spectrum_segment)")
        pre = self.preprocessor(records.fs, length=None)
        items = []
        for p in self.prepare(records) if prepared is None else prepared:
            size = p.signal.size
            n = self.model_.used_length(size)
            self.model_.check_length(n, "a record's length (whole=True)")
            items.append(pre.cut(p.signal, (size - n) // 2, n,
                                 reference=p.reference).astype(np.float32))
        return items

    def preprocess(self, records: Records, prepared: list[Prepared] | None = None
                   ) -> tuple[np.ndarray, np.ndarray]:
        """Network inputs of the records, (m, L) float32, and the record of each input.

        Inputs of one length, as :meth:`fit` trains on; see :meth:`whole_records`
        for the inputs of ``whole``. ``prepared``: the records as :meth:`prepare`
        gives them, when already made.
        """
        prepared = self.prepare(records) if prepared is None else prepared
        shortest = min(p.signal.size for p in prepared)
        length = self.length
        if length is None and self.window is None:
            length = shortest  # inputs of one length: the shortest record's
        pre = self.preprocessor(records.fs, length=length)
        if length is not None and length > shortest:
            raise ValueError(f"length = {length}: accepted 1 <= length <= {shortest} "
                             f"({pre.unit} of the shortest record)")
        items, owner = [], []
        for i, p in enumerate(prepared):
            for start in pre.starts(p.signal.size):
                items.append(pre.cut(p.signal, int(start),
                                     reference=p.reference).astype(np.float32))
                owner.append(i)
        return np.asarray(items, np.float32), np.asarray(owner, np.int64)

    # -- fit / predict --------------------------------------------------------------------

    def _net_kwargs(self, input_length: int) -> dict:
        return {**tied_to_length(self.net, input_length),
                **extra_input_sizes(self.scalars, self.record_spectrum,
                                    self.healthy_reference is not None,
                                    self.reference_channel)}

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
        prepared = self.prepare(train_records)
        x, owner = self.preprocess(train_records, prepared)
        train_items = ArrayItems(x, kinds[train_rows][owner],
                                 contributions[train_rows][owner], owner,
                                 _rows(self.extra_inputs(train_records, prepared), owner))
        val_items = None
        if val_records is not None and len(val_records):
            prepared = self.prepare(val_records)
            xv, owner_v = self.preprocess(val_records, prepared)
            val_items = ArrayItems(xv, val_kinds[owner_v], val_contrib[owner_v], owner_v,
                                   _rows(self.extra_inputs(val_records, prepared), owner_v))

        cuda_ids = [device.index or 0] if device.type == "cuda" else []
        with torch.random.fork_rng(devices=cuda_ids), deterministic(device.type == "cpu"):
            torch.manual_seed(self.seed)
            model = self._build(x.shape[-1]).to(device)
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
        self.input_length_, self.fs_ = int(x.shape[-1]), float(records.fs)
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
        return diagnosis_of(*self.record_outputs(records), self.thresholds_,
                            self.joint_)

    def record_outputs(self, records: Records) -> tuple[np.ndarray, np.ndarray]:
        """Per record, in order: presence scores (n, 6) and contribution logits (n, 6).

        Means over a record's windows, before any threshold
        (:func:`models.learned.training.diagnosis_of` makes the diagnosis of them).
        """
        self._check_fitted()
        if self.fs_ is not None and records.fs != self.fs_:
            raise ValueError(f"records at fs = {records.fs} Hz: this network was trained at "
                             f"{self.fs_} Hz")
        prepared = self.prepare(records)
        if self.whole:
            x = self.whole_records(records, prepared)
            owner = np.arange(len(x))
            sampler = {"batch_sampler": LengthBatches([v.shape[-1] for v in x],
                                                      self.batch_size)}
        else:
            x, owner = self.preprocess(records, prepared)
            self.model_.check_length(int(x.shape[-1]), self._length_name())
            sampler = {"batch_size": self.batch_size}
        dummy = np.zeros((len(x), N_KINDS))
        extras = _rows(self.extra_inputs(records, prepared), owner)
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
                               else reference.to_dict(),
                               "reference_channel": bool(self.reference_channel),
                               "reference_runs": int(self.reference_runs)}}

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
                                  out.healthy_reference is not None, out.reference_channel)
        if any(meta["net"].get(k, EXTRA_INPUT_DEFAULTS[k]) != v for k, v in sizes.items()):
            raise ValueError(f"{path}: its network's n_scalars / record_spectrum_bins / "
                             "record_spectrum_inputs / in_channels do not match its "
                             "preprocessing's scalars / record_spectrum / healthy_reference "
                             "/ reference_channel")
        out.device_ = resolve_device(device)
        out.model_ = WDCNN(**meta["net"]).to(out.device_)
        out.model_.load_state_dict(state["model"])
        out.model_.eval()
        out.input_length_, out.fs_ = meta["input_length"], meta.get("fs")
        out.thresholds_ = np.asarray(meta["thresholds"], np.float64)
        out.history_, out.best_epoch_ = state.get("history", []), state.get("best_epoch")
        return out
