"""A PyTorch Dataset over the HDF5 files of :mod:`datasets.store`.

:class:`IASDataset` serves one item per window of each selected record.
What an item goes through, in this order:

1. its record's row is read from ``signals`` (the clean carrier IAS
   [rad/s]; only that row is read, one HDF5 chunk);
2. noise (``snr_db``), in the time domain where a sensor measures: white
   Gaussian noise whose power is the power of the whole record's
   fluctuation (the IAS minus its mean) over ``10**(snr_db / 10)``, or,
   with a ``noise_floor``, the healthy gearbox's at the record's operating
   condition (a sensor's floor, which the faults do not raise). The
   level is set on the full stored record, before any cropping, so every
   window of a record carries the same noise level, and one noise
   realisation is drawn per record: overlapping windows of a record agree
   on the samples they share, like cuts of one measurement. The stream is
   seeded by ``(noise_seed, epoch, global record id)``, so an item gets the
   same noise in every process and on every access; :meth:`set_epoch`
   changes it (augmentation);
3. angular resampling (``order_domain=True``): the record is resampled to
   ``samples_per_rev`` samples per carrier revolution by
   :func:`sim.analysis.angular_resample`. The carrier IAS is the speed of
   the carrier, so the angle reference is the record itself: the *clean*
   IAS integrated, i.e. the true carrier angle an encoder's equal-angle
   pulses mark; the (noisy) signal is low-passed below the angle
   sampling's Nyquist frequency (anti-aliasing, so that noise above it does
   not fold into the orders kept) and interpolated at those angles. A
   record then spans as many samples as whole angle steps fit in its
   revolutions, which differs with speed; those lengths are computed when
   the Dataset is built, which reads every selected record once;
4. cropping to ``length`` samples (``crop``: the centre, a random offset
   seeded like the noise, or the start), then windowing (``window``,
   ``hop``): a segment of n samples yields ``(n - window) // hop + 1``
   windows. ``length``, ``window`` and ``hop`` count samples of the domain
   the item is in: time samples at fs, or angle samples (orders) with
   ``order_domain``;
5. normalisation of the item (``normalize``), on the item's own samples.

Normalisation takes away what the mean and the scale of a measured IAS say:
the carrier's speed and how strongly it fluctuates. ``scalars`` gives them
back as numbers beside the signal (:func:`record_scalars`), measured on the
whole noisy record in the time domain, before steps 3-5, so every window of
a record carries the same ones: ``mean_speed``, its mean [rad/s];
``log_rms``, ``log10`` of its fluctuation's RMS [log10(rad/s)]; and
``load_torque`` [N m], the one that is not in the signal but in the
operating condition a rig or a turbine's controller logs.

``record_spectrum`` gives each item the log power spectrum of its whole
record (:func:`record_log_spectrum`), in the item's domain, after step 3 and
before steps 4-5: a crop keeps the resolution of the record it came from.
Why: in the order domain a record of 2.5 to 5 carrier revolutions resolves
lines 0.4 to 0.2 orders apart, where a crop of two revolutions resolves 0.5,
and a race waviness's line can stand half an order from the healthy
gearbox's strongest one (docs/benchmark/README.md). With a
``healthy_reference`` (:class:`datasets.healthy_reference.HealthyReference`)
the item's ``record_spectrum`` has a second row: the record's absolute
spectrum minus the healthy gearbox's at the record's operating condition,
which keeps the lines' levels that the relative spectrum divides away.

Files are opened lazily: the constructor reads the small per-record arrays
(labels, operating conditions) once and closes the files; each process
opens its own read-only handles on its first item (the opening pid is
stored, so a forked DataLoader worker reopens), and pickling drops the
handles. The Dataset is therefore safe with ``DataLoader(num_workers > 0)``
under fork, forkserver or spawn.
"""

from __future__ import annotations

import math
import os

import numpy as np
import torch
import torch.utils.data

from .splits import RecordTable, open_file, read_table

NORMALIZE = ("none", "standardize", "nominal")
SCALARS = ("mean_speed", "log_rms", "load_torque")
"""Numbers a record can carry beside its signal (:func:`record_scalars`)."""


def _check_snr(snr_db):
    """None, a finite float [dB], or a (low, high) pair of them with low <= high."""
    def number(v):
        return (isinstance(v, (int, float, np.number)) and not isinstance(v, bool)
                and math.isfinite(v))

    if snr_db is None:
        return None
    if number(snr_db):
        return float(snr_db)
    if not isinstance(snr_db, (str, bytes)):
        try:
            pair = tuple(snr_db)
        except TypeError:
            pair = ()
        if len(pair) == 2 and all(number(v) for v in pair) and pair[0] <= pair[1]:
            return float(pair[0]), float(pair[1])
    raise ValueError(f"snr_db = {snr_db!r}: accepted a finite number [dB], a pair "
                     "[low, high] of them with low <= high, or None (clean)")


def add_noise(clean, snr_db: float, rng: np.random.Generator, power=None) -> np.ndarray:
    """The signal plus white Gaussian noise at an SNR.

    ``SNR = P / sigma^2`` in dB, per record (last axis). ``P`` is ``power``
    [signal units^2], broadcast against the records (e.g. the healthy
    gearbox's fluctuation power at each record's condition,
    :class:`datasets.noise_floor.NoiseFloor`), or, when None, each record's
    own fluctuation power ``mean((x - mean(x))^2)``.
    """
    clean = np.asarray(clean, dtype=np.float64)
    if power is None:
        fluct = clean - clean.mean(axis=-1, keepdims=True)
        power = np.mean(fluct * fluct, axis=-1, keepdims=True)
    else:
        power = np.asarray(power, dtype=np.float64)[..., None]
    sigma = np.sqrt(power / 10 ** (snr_db / 10))
    return clean + sigma * rng.standard_normal(clean.shape)


def normalise(x, mode: str) -> np.ndarray:
    """Normalise signals on their own samples (last axis), the ``normalize`` option.

    ``"none"``: unchanged. ``"standardize"``: minus the mean, over the
    standard deviation (1 where it is 0). ``"nominal"``: over the mean, minus
    1. Computed in float64.
    """
    if mode not in NORMALIZE:
        raise ValueError(f"normalize = {mode!r}: accepted one of {NORMALIZE}")
    x = np.asarray(x, dtype=np.float64)
    if mode == "standardize":
        std = x.std(axis=-1, keepdims=True)
        return (x - x.mean(axis=-1, keepdims=True)) / np.where(std > 0, std, 1.0)
    if mode == "nominal":
        return x / x.mean(axis=-1, keepdims=True) - 1.0
    return x.copy()
def check_scalars(scalars) -> tuple[str, ...]:
    """The ``scalars`` option as a tuple of names of :data:`SCALARS`, each once."""
    if scalars is None:
        return ()
    if isinstance(scalars, str):
        scalars = [scalars]
    names = tuple(str(v) for v in scalars)
    bad = [v for v in names if v not in SCALARS]
    if bad or len(set(names)) != len(names):
        raise ValueError(f"scalars = {list(names)}: accepted distinct names of {list(SCALARS)}")
    return names


def check_record_spectrum(spec) -> dict | None:
    """The ``record_spectrum`` option: None, or a dict of ``nfft``, ``bins``, ``floor_db``."""
    if spec is None:
        return None
    if not isinstance(spec, dict) or set(spec) - {"nfft", "bins", "floor_db"} \
            or not {"nfft", "bins"} <= set(spec):
        raise ValueError(f"record_spectrum = {spec!r}: accepted None or a dict of nfft, bins "
                         "and optionally floor_db")
    nfft, bins = spec["nfft"], spec["bins"]
    floor_db = spec.get("floor_db", -60.0)
    if isinstance(nfft, bool) or not isinstance(nfft, (int, np.integer)) or nfft < 2:
        raise ValueError(f"record_spectrum.nfft = {nfft!r}: accepted an integer >= 2 "
                         "(samples, at least the longest record)")
    if isinstance(bins, bool) or not isinstance(bins, (int, np.integer)) \
            or not 1 <= bins <= nfft // 2:
        raise ValueError(f"record_spectrum.bins = {bins!r}: accepted 1 <= bins <= nfft // 2 "
                         f"= {int(nfft) // 2}")
    if not (isinstance(floor_db, (int, float)) and -200.0 <= floor_db < 0.0):
        raise ValueError(f"record_spectrum.floor_db = {floor_db!r}: accepted -200 <= dB < 0")
    return {"nfft": int(nfft), "bins": int(bins), "floor_db": float(floor_db)}


def record_power(x, nfft: int, bins: int) -> tuple[np.ndarray, float]:
    """The periodogram of one whole record: bins 1 to ``bins`` and the power of all but DC.

    :func:`scipy.signal.periodogram` (the mean removed, a Hann window over the
    record's own length, zero-padded to ``nfft``), in (units of x)^2; bin k
    at k / nfft of the sampling rate.

    Raises
    ------
    ValueError
        If the record is longer than ``nfft`` samples.
    """
    import scipy.signal

    x = np.asarray(x, np.float64)
    if x.size > nfft:
        raise ValueError(f"record_spectrum.nfft = {nfft}: a record of {x.size} samples is "
                         f"longer; accepted nfft >= the longest record")
    _, power = scipy.signal.periodogram(x, window="hann", nfft=nfft, detrend="constant",
                                        scaling="spectrum")
    power = power[1:]
    return power[:bins], max(float(power.sum()), np.finfo(np.float64).tiny)


def record_log_spectrum(x, nfft: int, bins: int, floor_db: float = -60.0) -> np.ndarray:
    """The log power spectrum of one whole record, float32 (bins,): ``record_spectrum``.

    :func:`record_power` (DC left out; bin k at k / nfft of the sampling rate,
    e.g. order k / 8 at 1024 samples per revolution and nfft = 8192), each bin
    in dB re the power of all bins but DC, floored at ``floor_db``, then
    scaled as :meth:`models.cnn1d.WDCNN.log_spectrum` scales its input: 0 at
    the floor, 1 for a bin holding all the power.

    Raises
    ------
    ValueError
        If the record is longer than ``nfft`` samples.
    """
    return relative_log_spectrum(*record_power(x, nfft, bins), floor_db)


def relative_log_spectrum(power, total: float, floor_db: float = -60.0) -> np.ndarray:
    """:func:`record_log_spectrum` of a :func:`record_power` result (``power``, ``total``)."""
    db = 10.0 * np.log10(np.maximum(power / total, 10.0 ** (floor_db / 10.0)))
    return ((db - floor_db) / -floor_db).astype(np.float32)


def record_scalars(measured, names, load_torque: float | None = None) -> np.ndarray:
    """The ``scalars`` of one measured record, float64 (len(names),).

    Parameters
    ----------
    measured : array_like
        The record's IAS as measured, noise included [rad/s], in time, whole.
    names : sequence of str
        Names of :data:`SCALARS`: ``mean_speed`` (mean [rad/s]), ``log_rms``
        (``log10`` of the fluctuation's RMS [log10(rad/s)]; the RMS floored at
        1e-30 so a constant record gives a finite number), ``load_torque`` [N m].
    load_torque : float, optional
        The record's load torque [N m]; needed for ``load_torque`` only.
    """
    x = np.asarray(measured, dtype=np.float64)
    out = []
    for name in check_scalars(names):
        if name == "mean_speed":
            out.append(x.mean())
        elif name == "log_rms":
            out.append(np.log10(max(float(x.std()), 1e-30)))
        else:
            if load_torque is None or not np.isfinite(load_torque):
                raise ValueError("scalars = [..., 'load_torque']: the records' load torque "
                                 "is not known (Records.operating is None)")
            out.append(float(load_torque))
    return np.asarray(out, np.float64)


CROP = ("center", "random", None)
_NOISE_STREAM, _CROP_STREAM = 1, 2


def _positive_int(name: str, value, what: str) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) \
            or value < 1:
        raise ValueError(f"{name} = {value!r}: accepted an integer >= 1 ({what})")
    return int(value)


class IASDataset(torch.utils.data.Dataset):
    """Windows of IAS records with their labels, for PyTorch.

    Parameters
    ----------
    paths : path or sequence of paths
        Dataset files (:mod:`datasets.store` layout), concatenated in order:
        record ``r`` of file ``k`` has the global id ``offsets[k] + r``
        (see :mod:`datasets.splits`).
    records : sequence of int, optional
        Global ids of the records to serve, in this order (a split from
        :func:`datasets.splits.split_records`); all records when None.
    length : int, optional
        Crop each record to this many samples (see ``crop``); the whole
        record when None.
    crop : {"center", "random", None}
        Where the ``length`` samples are taken: the centre, a random offset
        (seeded by ``(noise_seed, epoch, record)``), or the start (None).
    window : int, optional
        Cut the (cropped) record into windows of this many samples; one item
        per record when None.
    hop : int, optional
        Samples between window starts (``window`` when None).
    normalize : {"none", "standardize", "nominal"}
        ``"none"``: the IAS [rad/s]. ``"standardize"``: the item minus its
        mean over the standard deviation of its fluctuation (dimensionless);
        the mean carries the operating speed and is removed. ``"nominal"``:
        the item over its mean, minus 1: the IAS relative to the nominal
        speed (dimensionless), which keeps the relative size of the
        fluctuation.
    snr_db : float or (float, float), optional
        Signal-to-noise ratio [dB] of added white Gaussian noise, defined on
        the power of the whole record's fluctuation (see the module
        docstring); clean when None. A pair ``(low, high)`` draws the SNR of
        each record uniformly in that range, anew with each epoch, from the
        same seeded stream as the noise (augmentation over noise levels).
    noise_seed : int
        Seed (>= 0) of the noise and of random crops.
    noise_floor : NoiseFloor, optional
        With ``snr_db``: the SNR is set on its power at each record's
        operating condition (the healthy gearbox's fluctuation, a sensor's
        floor: :mod:`datasets.noise_floor`) instead of on the record's own.
    order_domain : bool
        Resample each record to the carrier angle first (see the module
        docstring).
    samples_per_rev : int
        Samples per carrier revolution in the order domain (>= 2). The
        default 1024 keeps orders up to 512 of the carrier (at 1200 rpm
        input, about 1.6 kHz, above the 1 kHz band of the contribution
        labels).
    scalars : sequence of str
        Names of :data:`SCALARS` each item carries beside its signal (see the
        module docstring); none by default.
    record_spectrum : dict, optional
        ``nfft``, ``bins``, ``floor_db`` of the whole record's log spectrum
        each item carries (:func:`record_log_spectrum`; see the module
        docstring); ``nfft`` at least the longest selected record's samples.
    healthy_reference : HealthyReference or dict, optional
        With ``record_spectrum``: each item's ``record_spectrum`` becomes
        (2, bins), the relative spectrum and the residual against the healthy
        gearbox at the record's condition (see the module docstring). Made
        with the same ``record_spectrum``, ``order_domain``, ``samples_per_rev``.
    return_dict : bool
        Items are dicts (below); when False, ``(signal, kinds)`` tuples.

    Notes
    -----
    An item is a dict of tensors: ``signal`` float32 (1, L); ``kinds``
    float32 (6,) multi-hot in the order of :data:`sim.FAULT_KINDS`;
    ``class_id`` int64; ``contributions`` float32 (6,); ``planet`` int64
    (6,), -1 where a kind is absent; ``operating`` float32 (2,), the input
    speed [rpm] and the load torque [N m]; ``record`` int64, the global
    record id; ``window`` int64, the window's index in its record; with
    ``scalars``, ``scalars`` float32 (len(scalars),); with ``record_spectrum``,
    ``record_spectrum`` float32 (bins,), or (2, bins) with a ``healthy_reference``.

    Raises
    ------
    FileNotFoundError
        If a file does not exist.
    ValueError
        Naming the argument and its accepted range, for a file of another
        schema version, files that differ in fs or samples per record,
        records out of range, ``length`` or ``window`` longer than the
        shortest selected record, ``hop`` < 1, or an unknown ``normalize``,
        ``crop`` or scalar.
    """

    def __init__(self, paths, records=None, *, length: int | None = None,
                 crop: str | None = "center", window: int | None = None,
                 hop: int | None = None, normalize: str = "none",
                 snr_db: float | None = None, noise_seed: int = 0, noise_floor=None,
                 order_domain: bool = False, samples_per_rev: int = 1024,
                 scalars=(), record_spectrum: dict | None = None,
                 healthy_reference=None, return_dict: bool = True):
        if normalize not in NORMALIZE:
            raise ValueError(f"normalize = {normalize!r}: accepted one of {NORMALIZE}")
        if crop not in CROP:
            raise ValueError(f"crop = {crop!r}: accepted one of {CROP}")
        snr_db = _check_snr(snr_db)
        if isinstance(noise_seed, bool) or not isinstance(noise_seed, (int, np.integer)) \
                or noise_seed < 0:
            raise ValueError(f"noise_seed = {noise_seed!r}: accepted an integer >= 0")
        samples_per_rev = _positive_int("samples_per_rev", samples_per_rev,
                                        "samples per carrier revolution")
        if samples_per_rev < 2:
            raise ValueError(f"samples_per_rev = {samples_per_rev}: accepted an integer >= 2")
        if hop is not None and window is None:
            raise ValueError(f"hop = {hop!r} needs window: accepted hop only with a window")
        self.scalars = check_scalars(scalars)
        self.record_spectrum = check_record_spectrum(record_spectrum)
        self.healthy_reference = None
        if healthy_reference is not None:
            from .healthy_reference import HealthyReference

            self.healthy_reference = HealthyReference.from_dict(healthy_reference)
            self.healthy_reference.check_matches(self.record_spectrum, order_domain,
                                                 samples_per_rev)
        self.table: RecordTable = read_table(paths)
        self.paths = self.table.paths
        self.fs = self.table.fs
        self.records = self._check_records(records)
        if self.healthy_reference is not None and self.records.size:
            for speed, load in np.unique(np.column_stack(
                    [self.table.input_speed_rpm[self.records],
                     self.table.load_torque[self.records]]), axis=0):
                self.healthy_reference.at(speed, load)  # every condition known, before work
        self.noise_floor = noise_floor
        self._noise_power = {}  # record id -> the floor's power at its condition
        if noise_floor is not None and self.records.size:
            powers = noise_floor.at(np.column_stack([self.table.input_speed_rpm[self.records],
                                                     self.table.load_torque[self.records]]))
            self._noise_power = dict(zip(self.records.tolist(), powers.tolist(), strict=True))
        self.crop, self.normalize = crop, normalize
        self.snr_db = snr_db
        self.noise_seed, self.epoch = int(noise_seed), 0
        self.order_domain, self.samples_per_rev = bool(order_domain), samples_per_rev
        self.return_dict = bool(return_dict)
        self._files: list = [None] * len(self.paths)
        self._pid: int | None = None

        self.record_lengths = self._record_lengths()
        """Samples of each selected record in the item's domain, before cropping."""
        shortest = int(self.record_lengths.min()) if self.records.size else None
        unit = "angle samples" if self.order_domain else "samples"
        if self.record_spectrum and self.records.size \
                and self.record_lengths.max() > self.record_spectrum["nfft"]:
            raise ValueError(f"record_spectrum.nfft = {self.record_spectrum['nfft']}: the "
                             f"longest selected record spans {int(self.record_lengths.max())} "
                             f"{unit}; accepted nfft >= that")
        if length is not None:
            length = _positive_int("length", length, unit)
            if shortest is not None and length > shortest:
                raise ValueError(f"length = {length}: accepted 1 <= length <= {shortest} "
                                 f"({unit} of the shortest selected record)")
        self.length = length
        segment = np.full(self.records.size, length, np.int64) if length is not None \
            else self.record_lengths
        if window is not None:
            window = _positive_int("window", window, unit)
            limit = int(segment.min()) if segment.size else None
            if limit is not None and window > limit:
                raise ValueError(f"window = {window}: accepted 1 <= window <= {limit} "
                                 f"({unit} of the shortest selected record"
                                 f"{' after cropping to length' if length else ''})")
            hop = window if hop is None else hop
            if isinstance(hop, bool) or not isinstance(hop, (int, np.integer)) or hop < 1:
                raise ValueError(f"hop = {hop!r}: accepted an integer >= 1 ({unit} between "
                                 "window starts)")
            hop = int(hop)
            self.n_windows = (segment - window) // hop + 1
        else:
            self.n_windows = np.ones(self.records.size, np.int64)
        self.window, self.hop = window, hop
        self._segment = segment
        position = np.repeat(np.arange(self.records.size), self.n_windows)
        first = np.concatenate([[0], np.cumsum(self.n_windows)[:-1]]).astype(np.int64)
        self.item_index = np.stack(
            [position, np.arange(position.size) - np.repeat(first, self.n_windows)], axis=1
        ).astype(np.int64) if position.size else np.zeros((0, 2), np.int64)
        """(position in ``records``, window) of each item."""

    # -- construction helpers -------------------------------------------------------------

    def _check_records(self, records) -> np.ndarray:
        n = self.table.n_records
        if records is None:
            return np.arange(n, dtype=np.int64)
        arr = np.asarray(records)
        if arr.ndim != 1 or not (arr.size == 0 or np.issubdtype(arr.dtype, np.integer)):
            raise ValueError(f"records has shape {arr.shape} and dtype {arr.dtype}: accepted "
                             "a 1-D sequence of integer global record ids")
        arr = arr.astype(np.int64)
        bad = arr[(arr < 0) | (arr >= n)]
        if bad.size:
            raise ValueError(f"records contains {bad[:5].tolist()}: accepted global record "
                             f"ids 0 <= id < {n} (the records of {len(self.paths)} file(s))")
        return arr

    def _record_lengths(self) -> np.ndarray:
        if not self.order_domain:
            return np.full(self.records.size, self.table.n_samples, np.int64)
        out = np.empty(self.records.size, np.int64)
        file, row = self.table.locate(self.records)
        for k, path in enumerate(self.paths):
            where = np.flatnonzero(file == k)
            if not where.size:
                continue
            rows, inverse = np.unique(row[where], return_inverse=True)
            lengths = np.empty(rows.size, np.int64)
            with open_file(path) as f:
                for start in range(0, rows.size, 256):
                    chunk = rows[start:start + 256]
                    block = f["signals"][chunk] + f["records/nominal_speed"][chunk][:, None]
                    for j, x in enumerate(block):
                        lengths[start + j] = self._angle_samples(x)
            out[where] = lengths[inverse]
        return out

    def _theta(self, x: np.ndarray) -> np.ndarray:
        import scipy.integrate

        return scipy.integrate.cumulative_trapezoid(np.asarray(x, float), dx=1.0 / self.fs,
                                                    initial=0.0)

    def _angle_samples(self, x: np.ndarray) -> int:
        """Samples :func:`sim.analysis.angular_resample` gives for this clean record."""
        if np.any(x <= 0):
            raise ValueError("a record's IAS is <= 0 rad/s somewhere: accepted records with a "
                             "positive speed for order_domain=True")
        return int(np.arange(0.0, self._theta(x)[-1], 2 * np.pi / self.samples_per_rev).size)

    # -- file handles ---------------------------------------------------------------------

    def _file(self, k: int):
        pid = os.getpid()
        if self._pid != pid:  # first access in this process (or a forked copy)
            self._files = [None] * len(self.paths)
            self._pid = pid
        if self._files[k] is None:
            self._files[k] = open_file(self.paths[k])
        return self._files[k]

    def close(self) -> None:
        """Close this process's file handles (they reopen on the next access)."""
        if self._pid == os.getpid():
            for f in self._files:
                if f is not None:
                    f.close()
        self._files = [None] * len(self.paths)
        self._pid = None

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_files"] = [None] * len(self.paths)
        state["_pid"] = None
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)

    # -- items ----------------------------------------------------------------------------

    def set_epoch(self, epoch: int) -> None:
        """Draw new noise and random crops: the streams are seeded with the epoch too.

        Workers get the epoch when they start, so call it before iterating a
        DataLoader (not with ``persistent_workers=True``).
        """
        if isinstance(epoch, bool) or not isinstance(epoch, (int, np.integer)) or epoch < 0:
            raise ValueError(f"epoch = {epoch!r}: accepted an integer >= 0")
        self.epoch = int(epoch)

    def _rng(self, record: int, stream: int) -> np.random.Generator:
        return np.random.default_rng(
            np.random.SeedSequence([self.noise_seed, self.epoch, int(record), stream]))

    def __len__(self) -> int:
        return int(self.item_index.shape[0])

    def read_record(self, record: int) -> np.ndarray:
        """The clean IAS of one global record id [rad/s], float64.

        The file stores the fluctuation about the nominal carrier speed in
        float32; the nominal speed is added back here, in float64.
        """
        file, row = self.table.locate([record])
        stored = self._file(int(file[0]))["signals"][int(row[0])]
        return stored.astype(np.float64) + self.table.nominal_speed[record]

    def measured(self, record: int) -> tuple[np.ndarray, np.ndarray]:
        """The clean IAS of a global record id and the IAS as measured (noise added) [rad/s]."""
        clean = self.read_record(record)
        if self.snr_db is None:
            return clean, clean
        rng = self._rng(record, _NOISE_STREAM)
        snr = rng.uniform(*self.snr_db) if isinstance(self.snr_db, tuple) else self.snr_db
        power = None
        if self.noise_floor is not None:  # looked up once per selected record, at __init__
            power = self._noise_power.get(int(record))
            if power is None:
                power = self.noise_floor.at([[self.table.input_speed_rpm[record],
                                              self.table.load_torque[record]]])[0]
        return clean, add_noise(clean, snr, rng, power)

    def signal(self, index: int) -> np.ndarray:
        """The signal of item ``index`` as a float64 array (L,) (see the module docstring)."""
        return self._item(index)[0]

    def _item(self, index: int) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        position, w = (int(v) for v in self.item_index[index])
        record = int(self.records[position])
        clean, x = self.measured(record)
        scalars = record_scalars(x, self.scalars, self.table.load_torque[record])
        if self.order_domain:
            from sim.analysis import angular_resample

            _, x = angular_resample(x, clean, self.fs, self.samples_per_rev)
            x = x[: self.record_lengths[position]]
        spectrum = None
        if self.healthy_reference is not None:
            spectrum = self.healthy_reference.rows(x, self.table.input_speed_rpm[record],
                                                   self.table.load_torque[record])
        elif self.record_spectrum:
            spectrum = record_log_spectrum(x, **self.record_spectrum)
        start = 0
        if self.length is not None:
            spare = x.size - self.length
            if self.crop == "center":
                start = spare // 2
            elif self.crop == "random":
                start = int(self._rng(record, _CROP_STREAM).integers(spare + 1))
            x = x[start:start + self.length]
        if self.window is not None:
            x = x[w * self.hop: w * self.hop + self.window]
        return normalise(x, self.normalize), scalars, spectrum

    def __getitem__(self, index):
        if isinstance(index, (torch.Tensor, np.integer)):
            index = int(index)
        n = len(self)
        if not isinstance(index, int) or not -n <= index < n:
            raise IndexError(f"index {index!r}: accepted an integer, -{n} <= index < {n}")
        index %= n
        position, w = (int(v) for v in self.item_index[index])
        record = int(self.records[position])
        t = self.table
        x, scalars, spectrum = self._item(index)
        signal = torch.from_numpy(x.astype(np.float32)[None, :])
        kinds = torch.from_numpy(t.kinds[record].astype(np.float32))
        if not self.return_dict:
            return signal, kinds
        item = {
            "signal": signal,
            "kinds": kinds,
            "class_id": torch.tensor(int(t.class_id[record]), dtype=torch.int64),
            "contributions": torch.from_numpy(t.contributions[record].astype(np.float32)),
            "planet": torch.from_numpy(t.planet[record].astype(np.int64)),
            "operating": torch.tensor([t.input_speed_rpm[record], t.load_torque[record]],
                                      dtype=torch.float32),
            "record": torch.tensor(record, dtype=torch.int64),
            "window": torch.tensor(w, dtype=torch.int64),
        }
        if self.scalars:
            item["scalars"] = torch.from_numpy(scalars.astype(np.float32))
        if spectrum is not None:
            item["record_spectrum"] = torch.from_numpy(spectrum)
        return item

    # -- bulk labels ----------------------------------------------------------------------

    def labels(self, per_item: bool = False) -> dict[str, np.ndarray]:
        """Labels of the selected records, as numpy arrays, without reading signals.

        Parameters
        ----------
        per_item : bool
            One row per item (window) instead of one per selected record.

        Returns
        -------
        dict
            ``record`` int64 (global ids), ``kinds`` uint8 (n, 6),
            ``class_id`` int64, ``contributions`` float32 (n, 6), ``planet``
            int8 (n, 6), ``operating`` float64 (n, 2) [rpm, N m]; with
            ``per_item`` also ``window`` int64.
        """
        ids = self.records[self.item_index[:, 0]] if per_item else self.records
        t = self.table
        out = {"record": ids.copy(), "kinds": t.kinds[ids], "class_id":
               t.class_id[ids].astype(np.int64), "contributions": t.contributions[ids],
               "planet": t.planet[ids],
               "operating": np.stack([t.input_speed_rpm[ids], t.load_torque[ids]], axis=1)}
        if per_item:
            out["window"] = self.item_index[:, 1].copy()
        return out

    def __repr__(self) -> str:
        return (f"IASDataset({len(self.records)} records, {len(self)} items, "
                f"files={[str(p) for p in self.paths]}, length={self.length}, "
                f"crop={self.crop!r}, window={self.window}, hop={self.hop}, "
                f"normalize={self.normalize!r}, snr_db={self.snr_db}, "
                f"order_domain={self.order_domain}, scalars={list(self.scalars)}, "
                f"record_spectrum={self.record_spectrum})")
