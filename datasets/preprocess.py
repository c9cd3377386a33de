"""One measured IAS record turned into a network's inputs: one path for training, evaluation
and inference.

:class:`Preprocessor` holds the settings of ``data.*`` (``order_domain``,
``samples_per_rev``, ``length``, ``crop``, ``window``, ``hop``, ``normalize``,
``scalars``, ``record_spectrum``, ``healthy_reference``) and applies them to
one record as measured, in this order:

1. ``scalars`` (:func:`~datasets.features.record_scalars`) of the whole
   record, in time, noise included: what normalization takes away;
2. with ``order_domain``, the record resampled to the carrier angle
   (:func:`~datasets.features.angle_domain`). **The angle reference is the
   measured record itself**: a deployed diagnoser has no clean twin of what
   it measures, so training and evaluation read records the same way and a
   network is scored on what it would meet;
3. ``record_spectrum`` of the whole (resampled) record
   (:func:`~datasets.features.record_log_spectrum`), with a
   ``healthy_reference`` a second row, its residual against the healthy
   gearbox at the record's operating condition, or, with a
   :class:`~datasets.healthy_reference.StoredReference`, against the
   record's own unit's healthy run (given with the record, prepared the same way);
4. a crop of ``length`` samples (:func:`~datasets.features.crop_start`), then
   windows of ``window`` samples every ``hop``
   (:func:`~datasets.features.window_starts`), each normalized on its own
   samples (:func:`~datasets.features.normalize`); with ``reference_channel``,
   each paired with the stored reference's window at the same place
   (:func:`~datasets.features.normalize_pair`).

Noise is not added here: :class:`datasets.torch_dataset.IASDataset` adds it
(training, evaluation) and the benchmark adds its own (a seeded stream of its
own), before the record comes in. :class:`models.learned.cnn_diagnoser.CNNDiagnoser`
and IASDataset both call this class; a test holds their inputs equal.
Torch-free, like :mod:`datasets.features`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from .features import (
    CROP,
    angle_domain,
    check_normalize,
    check_record_spectrum,
    check_scalars,
    crop_start,
    normalize,
    normalize_pair,
    positive_int,
    record_log_spectrum,
    record_scalars,
    to_length,
    window_starts,
)
from .healthy_reference import HealthyReference, StoredReference, reference_from_dict


@dataclass(frozen=True)
class Prepared:
    """One record as :meth:`Preprocessor.record` prepares it.

    Attributes
    ----------
    signal : ndarray
        The whole record in the inputs' domain, float64: the IAS [rad/s] at fs,
        or at ``samples_per_rev`` samples per carrier revolution.
    extras : dict
        What a network reads beside each of the record's inputs, by the name of
        its keyword argument: ``scalars`` float32 (len(scalars),) and
        ``record_spectrum`` float32 (bins,), or (2, bins) with a healthy reference.
    """

    signal: np.ndarray
    extras: dict = field(default_factory=dict)
    reference: np.ndarray | None = None
    """With ``reference_channel``: the record's healthy reference prepared the same way, at
    the record's length (each input's second channel is cut from it)."""


@dataclass(frozen=True)
class Preprocessor:
    """The settings that turn a measured record into inputs, checked (see the module docstring).

    Parameters
    ----------
    fs : float
        Sampling rate of the records [Hz].
    order_domain : bool
        Resample each record to the carrier angle first, with the record
        itself as the angle reference.
    samples_per_rev : int
        Samples per carrier revolution in the order domain (>= 2).
    length : int, optional
        Crop each record (in the inputs' domain) to this many samples; the
        whole record when None.
    crop : {"center", "random", None}
        Where the crop is taken: the centre, a random offset (drawn from the
        ``rng`` of :meth:`starts`), or the start.
    window, hop : int, optional
        Cut the (cropped) record into windows of ``window`` samples every
        ``hop`` (``window`` when None); one input per record without.
    normalize : {"none", "standardize", "nominal"}
        :func:`datasets.features.normalize` of each input.
    scalars : sequence of str
        Names of :data:`datasets.features.SCALARS` each input carries.
    record_spectrum : dict, optional
        ``nfft``, ``bins``, ``floor_db`` of the whole record's log spectrum each
        input carries.
    healthy_reference : HealthyReference, StoredReference or dict, optional
        With ``record_spectrum``: a second spectrum row, the residual against
        the healthy gearbox at the record's operating condition
        (HealthyReference), or against the record's own healthy reference
        given to :meth:`record` (StoredReference). Made with the same
        ``record_spectrum``, ``order_domain`` and ``samples_per_rev``.
    reference_channel : bool
        Each input a pair ``(2, L)``: the record's window and its stored healthy
        reference's at the same place (:func:`datasets.features.normalize_pair`), so that
        the time and crop-spectrum branches read the reference too. Needs a
        StoredReference ``healthy_reference``.
    reference_runs : int
        With a StoredReference: the healthy runs of the record's unit at its condition
        whose spectra the residual row averages (:meth:`record` is then given them,
        (reference_runs, m), the record's own first); the reference channel and the
        scalars read the first.

    Raises
    ------
    ValueError
        Naming the field and its accepted range.
    """

    fs: float
    order_domain: bool = False
    samples_per_rev: int = 1024
    length: int | None = None
    crop: str | None = "center"
    window: int | None = None
    hop: int | None = None
    normalize: str = "none"
    scalars: tuple = ()
    record_spectrum: dict | None = None
    healthy_reference: HealthyReference | StoredReference | dict | None = None
    reference_channel: bool = False
    reference_runs: int = 1

    def __post_init__(self) -> None:
        def put(name, value):
            object.__setattr__(self, name, value)

        fs = self.fs
        if isinstance(fs, bool) or not isinstance(fs, (int, float, np.number)) \
                or not math.isfinite(fs) or fs <= 0:
            raise ValueError(f"fs = {fs!r}: accepted a sampling rate > 0 Hz")
        put("fs", float(fs))
        put("order_domain", bool(self.order_domain))
        spr = positive_int("samples_per_rev", self.samples_per_rev,
                           "samples per carrier revolution")
        if spr < 2:
            raise ValueError(f"samples_per_rev = {spr}: accepted an integer >= 2")
        put("samples_per_rev", spr)
        check_normalize(self.normalize)
        if self.crop not in CROP:
            raise ValueError(f"crop = {self.crop!r}: accepted one of {CROP}")
        unit = self.unit
        if self.length is not None:
            put("length", positive_int("length", self.length, unit))
        if self.hop is not None and self.window is None:
            raise ValueError(f"hop = {self.hop!r} needs window: accepted hop only with a "
                             "window")
        if self.window is not None:
            window = positive_int("window", self.window, unit)
            if self.length is not None and window > self.length:
                raise ValueError(f"window = {window}: accepted 1 <= window <= {self.length} "
                                 "(length)")
            put("window", window)
            put("hop", window if self.hop is None else
                positive_int("hop", self.hop, f"{unit} between window starts"))
        put("scalars", check_scalars(self.scalars))
        put("record_spectrum", check_record_spectrum(self.record_spectrum))
        if self.healthy_reference is not None:
            reference = reference_from_dict(self.healthy_reference)
            reference.check_matches(self.record_spectrum, self.order_domain,
                                    self.samples_per_rev)
            put("healthy_reference", reference)
        put("reference_channel", bool(self.reference_channel))
        runs = self.reference_runs
        if isinstance(runs, bool) or not isinstance(runs, (int, np.integer)) or runs < 1:
            raise ValueError(f"reference_runs = {runs!r}: accepted an integer >= 1 (healthy "
                             "runs averaged)")
        put("reference_runs", int(runs))
        if runs > 1 and not isinstance(self.healthy_reference, StoredReference):
            raise ValueError(f"reference_runs = {runs} averages stored healthy runs: accepted "
                             "with a StoredReference healthy_reference "
                             "(data.healthy_reference=stored)")
        if self.reference_channel and not isinstance(self.healthy_reference, StoredReference):
            raise ValueError("reference_channel = True reads each record's own healthy "
                             "reference: accepted with a StoredReference healthy_reference "
                             "(data.healthy_reference=stored)")

    @property
    def unit(self) -> str:
        """What ``length``, ``window`` and ``hop`` count: samples, or angle samples."""
        return "angle samples" if self.order_domain else "samples"

    def replace(self, **changes) -> Preprocessor:
        """A copy with some settings changed (checked again)."""
        return dataclasses.replace(self, **changes)

    # -- one record -----------------------------------------------------------------------

    def check_conditions(self, operating) -> None:
        """Raise ValueError unless the records' operating conditions give what is needed.

        ``operating``: (n, 2) input speed [rpm] and load torque [N m] of each
        record, or None where unknown. ``load_torque`` among the ``scalars``
        needs them, and a ``healthy_reference`` needs them and must hold each
        condition: checked here, before any record is read.
        """
        if operating is None:
            if "load_torque" in self.scalars:
                raise ValueError(f"scalars = {list(self.scalars)}: 'load_torque' needs the "
                                 "records' operating conditions (operating is None)")
            if isinstance(self.healthy_reference, HealthyReference):
                raise ValueError("healthy_reference: the records' operating conditions are "
                                 "needed (operating is None)")
            return
        if isinstance(self.healthy_reference, HealthyReference):
            for speed, load in np.unique(np.asarray(operating, np.float64).reshape(-1, 2),
                                         axis=0):
                self.healthy_reference.at(speed, load)

    @property
    def stored_reference(self) -> bool:
        """Whether :meth:`record` needs each record's own healthy reference."""
        return isinstance(self.healthy_reference, StoredReference)

    def record(self, measured, operating=None, *, n_samples: int | None = None,
               reference=None) -> Prepared:
        """Steps 1-3 of the module docstring: the record in the inputs' domain, and its extras.

        Parameters
        ----------
        measured : array_like
            One record's IAS as measured, noise included [rad/s], (n,) at ``fs``.
        operating : (float, float), optional
            Its input speed [rpm] and load torque [N m]; needed for
            ``load_torque`` and a ``healthy_reference``.
        n_samples : int, optional
            Fix the record's length in the inputs' domain
            (:func:`datasets.features.to_length`), before its spectrum: what
            IASDataset does so that a record's items keep one shape while the
            noise, and with it the measured angle, changes by epoch.
        reference : array_like, optional
            The record's own healthy reference as measured [rad/s], (m,) at
            ``fs``: needed with a StoredReference (and refused without one); with
            ``reference_runs`` k > 1, k healthy runs (k, m), its own first.
        """
        measured = np.asarray(measured, np.float64)
        if measured.ndim != 1:
            raise ValueError(f"measured has shape {measured.shape}: accepted one record (n,)")
        if self.stored_reference != (reference is not None):
            raise ValueError("reference: accepted the record's own healthy reference exactly "
                             "when healthy_reference is a StoredReference"
                             f" (it is {type(self.healthy_reference).__name__})")
        if reference is not None:
            reference = np.asarray(reference, np.float64)
            runs = self.reference_runs
            if (reference.shape[:-1], reference.ndim) != (((runs,), 2) if runs > 1
                                                          else ((), 1)):
                raise ValueError(f"reference has shape {reference.shape}: accepted "
                                 + (f"({runs}, m), reference_runs healthy runs"
                                    if runs > 1 else "(m,), one healthy run"))
        if operating is None:
            self.check_conditions(None)  # raises where a setting needs the condition
        else:
            operating = tuple(float(v) for v in operating)
        own = reference if reference is None or reference.ndim == 1 else reference[0]
        extras = {}
        if self.scalars:
            extras["scalars"] = record_scalars(
                measured, self.scalars, None if operating is None else operating[1],
                reference=own).astype(np.float32)
        signal = angle_domain(measured, self.fs, self.samples_per_rev) \
            if self.order_domain else measured
        if n_samples is not None:
            signal = to_length(signal, int(n_samples))
        ref = self._prepared_reference(reference, signal.size) if self.stored_reference \
            else None
        if self.record_spectrum:
            if self.stored_reference:
                extras["record_spectrum"] = self.healthy_reference.rows(signal, ref)
            elif self.healthy_reference is not None:
                extras["record_spectrum"] = self.healthy_reference.rows(signal, *operating)
            else:
                extras["record_spectrum"] = record_log_spectrum(signal, **self.record_spectrum)
        if ref is not None and ref.ndim == 2:
            ref = ref[0]  # the channel: the record's own reference
        return Prepared(signal, extras, ref if self.reference_channel else None)

    def _prepared_reference(self, reference, n_samples: int) -> np.ndarray:
        """A record's healthy reference (m,) in the record's domain, at the record's
        length; or each of several runs (k, m)."""
        reference = np.asarray(reference, np.float64)
        if reference.ndim == 2:
            return np.stack([self._prepared_reference(r, n_samples) for r in reference])
        if self.order_domain:
            reference = angle_domain(reference, self.fs, self.samples_per_rev)
        return to_length(reference, n_samples)

    def starts(self, n: int, rng: np.random.Generator | None = None) -> np.ndarray:
        """Step 4's places: the start of each input in a prepared record of n samples.

        The crop's start (``rng`` draws a random one) plus each window's.

        Raises
        ------
        ValueError
            If the record is shorter than ``length``, or than ``window``.
        """
        unit = self.unit
        if self.length is not None and self.length > n:
            raise ValueError(f"length = {self.length}: accepted 1 <= length <= {n} ({unit} "
                             "of the record)")
        segment = self.length if self.length is not None else n
        if self.window is not None and self.window > segment:
            raise ValueError(f"window = {self.window}: accepted 1 <= window <= {segment} "
                             f"({unit} of the record"
                             f"{' after cropping to length' if self.length else ''})")
        return crop_start(n, self.length, self.crop, rng) + \
            window_starts(segment, self.window, self.hop)

    def width(self, n: int) -> int:
        """Samples of each input of a prepared record of n samples."""
        return self.window or self.length or int(n)

    def cut(self, signal, start: int, width: int | None = None, reference=None) -> np.ndarray:
        """One input: ``width`` samples (:meth:`width` when None) from ``start``, normalized,
        float64 (L,); with ``reference`` (a prepared record's, ``reference_channel``), the
        pair of it and the reference's window there, (2, L)."""
        signal = np.asarray(signal)
        width = self.width(signal.size) if width is None else int(width)
        if not 0 <= start <= signal.size - width:
            raise ValueError(f"an input of {width} {self.unit} from {start}: accepted one "
                             f"inside the record's {signal.size}")
        if reference is not None:
            return normalize_pair(signal[start:start + width],
                                  np.asarray(reference)[start:start + width], self.normalize)
        return normalize(signal[start:start + width], self.normalize)

    def __call__(self, measured, operating=None, *, rng: np.random.Generator | None = None,
                 n_samples: int | None = None, reference=None) -> tuple[np.ndarray, dict]:
        """Every input of one measured record, float32 (m, L) ((m, 2, L) with
        ``reference_channel``), and its extras.

        :meth:`record`, :meth:`starts`, :meth:`cut`: what a network reads of
        the record (see the module docstring).
        """
        prepared = self.record(measured, operating, n_samples=n_samples, reference=reference)
        signal = prepared.signal
        inputs = [self.cut(signal, s, reference=prepared.reference)
                  for s in self.starts(signal.size, rng)]
        return np.asarray(inputs, np.float32), prepared.extras
