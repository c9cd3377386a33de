"""A PyTorch Dataset over the HDF5 files of :mod:`datasets.store`.

:class:`IASDataset` serves one item per window of each selected record.
What an item goes through, in this order:

1. its record's row is read from ``signals`` (the clean, true carrier IAS
   [rad/s]; only that row is read, one HDF5 chunk); with ``measure=True``
   (off by default), the IAS its unit's encoder measures of it instead
   (:mod:`datasets.measurement`: the file's ``dataset.encoder``, the unit's
   line errors, the record's encoder seed);
2. noise (``snr_db``), in the time domain where a sensor measures: white
   Gaussian noise whose power is the power of the whole record's
   fluctuation (the IAS minus its mean) over ``10**(snr_db / 10)``, or,
   with a ``noise_floor``, the healthy gearbox's at the record's operating
   condition (a sensor's floor, which the faults do not raise), or, with
   ``snr_on="reference"``, the record's own healthy reference's (its unit,
   healthy, at its condition: the file's ``references``, measured too with
   ``measure``). The
   level is set on the full stored record, before any cropping, so every
   window of a record carries the same noise level, and one noise
   realisation is drawn per record: overlapping windows of a record agree
   on the samples they share, like cuts of one measurement. The stream is
   seeded by ``(noise_seed, epoch, global record id)``, so an item gets the
   same noise in every process and on every access; :meth:`set_epoch`
   changes it (augmentation);
3. the rest is :class:`datasets.preprocess.Preprocessor`'s, the path
   :class:`models.learned.cnn_diagnoser.CNNDiagnoser` reads records by too: the
   ``scalars`` of the whole noisy record in time; angular resampling
   (``order_domain=True``) to ``samples_per_rev`` samples per carrier
   revolution, with the *measured* (noisy) record as its own angle
   reference, as a deployed diagnoser has no other, after a low-pass below
   the angle sampling's Nyquist frequency; the ``record_spectrum`` of the
   whole (resampled) record; a crop to ``length`` samples (``crop``: the
   centre, a random offset seeded like the noise, or the start), windows
   (``window``, ``hop``: a segment of n samples yields
   ``(n - window) // hop + 1``), and the ``normalize`` option on each item's
   own samples. ``length``, ``window`` and ``hop`` count samples of the
   domain the item is in: time samples at fs, or angle samples (orders) with
   ``order_domain``.

A record's length in the order domain differs with its speed, and the
Dataset needs it to count its items: it is computed once, when the Dataset
is built, from the stored (clean) record (:attr:`IASDataset.record_lengths`;
this reads every selected record once). The noisy record's own angle can
span a sample more or fewer (its noise integrates to a small angle error);
it is cut to that length, or its last sample repeated
(:func:`datasets.features.to_length`), so that a record's items keep one
shape in every epoch.

Normalization takes away what the mean and the scale of a measured IAS say:
the carrier's speed and how strongly it fluctuates. ``scalars`` gives them
back as numbers beside the signal (:func:`datasets.features.record_scalars`):
``mean_speed``, its mean [rad/s]; ``log_rms``, ``log10`` of its
fluctuation's RMS [log10(rad/s)]; and ``load_torque`` [N m], the one that is
not in the signal but in the operating condition a rig or a turbine's
controller logs.

``record_spectrum`` gives each item the log power spectrum of its whole
record (:func:`datasets.features.record_log_spectrum`), in the item's
domain, before cropping: a crop keeps the resolution of the record it came
from. Why: in the order domain a record of 2.5 to 5 carrier revolutions
resolves lines 0.4 to 0.2 orders apart, where a crop of two revolutions
resolves 0.5, and a race waviness's line can stand half an order from the
healthy gearbox's strongest one (docs/benchmark/NOTEBOOK.md). With a
``healthy_reference`` (:class:`datasets.healthy_reference.HealthyReference`)
the item's ``record_spectrum`` has a second row: the record's absolute
spectrum minus the healthy gearbox's at the record's operating condition,
which keeps the lines' levels that the relative spectrum divides away. With a
:class:`~datasets.healthy_reference.StoredReference` that row is against the
record's own healthy reference (the file's ``references``), measured as the
record is: the encoder (with ``measure``), then noise of the record's noise
power at its SNR, from a stream of its own (the same sensor, another run).

Files are opened lazily: the constructor reads the small per-record arrays
(labels, operating conditions) once and closes the files; each process
opens its own read-only handles on its first item (the opening pid is
stored, so a forked DataLoader worker reopens), and pickling drops the
handles. The Dataset is therefore safe with ``DataLoader(num_workers > 0)``
under fork, forkserver or spawn.
"""

from __future__ import annotations

import os

import numpy as np
import torch
import torch.utils.data

from .features import add_noise, angle_samples, check_snr, vibration_power
from .healthy_reference import reference_runs as healthy_runs_of
from .measured_store import cached_measured
from .measurement import FileEncoder
from .preprocess import Preprocessor
from .splits import RecordTable, open_file, read_table

_NOISE_STREAM, _CROP_STREAM, _REFERENCE_NOISE_STREAM = 1, 2, 3
_REFERENCE_RUN_STREAM = 10  # + m: the noise of a record's m-th further healthy run
SNR_ON = ("record", "reference", "vibration")
CONTRIBUTION_LABELS = ("energy", "coherence")
"""The contribution label served: each fault's energy share (schema 2's primary,
``labels/contributions``) or the seed paper's coherence share
(``labels/contributions_coherence``: schema 1's only label, kept for its figures)."""
"""Whose fluctuation power ``snr_db`` is set on (:class:`IASDataset`)."""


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
    snr_on : {"record", "reference"}
        With ``snr_db``, whose fluctuation power the SNR is set on: the record's
        own (the default), or its healthy reference's (``references``, schema-2
        files made with ``dataset.reference``; as measured, with ``measure``): a
        sensor's floor at the record's own unit and condition. Not with
        ``noise_floor``. ``vibration``: the power of the record's true healthy
        reference above ``noise_cut_hz`` (:func:`datasets.features.vibration_power`):
        the healthy gearbox's own vibration, not the speed loop's wander (the schema-2.1
        benchmark's axis, docs/benchmark/DEFINITION_2_1.md).
    noise_cut_hz : float, optional
        With ``snr_on = "vibration"``: the cut [Hz], 0 < cut < fs / 2.
    measure : bool
        Serve the IAS the file's encoder measures of each record
        (:class:`datasets.measurement.FileEncoder`; schema-2 files made with a
        ``dataset.encoder``) instead of the true IAS (the default).
    contribution_label : {"energy", "coherence"}
        Which contribution label items carry (:data:`CONTRIBUTION_LABELS`).
    cache_measured : bool
        With ``measure``, keep each record's (and reference's) measured IAS in
        memory after its first read (float64, 8 bytes a sample: 1.3 GB for
        10,000 records of 8192 samples with their references): the encoder is
        deterministic and the noise comes after it, so every epoch after the
        first skips it, about half of an item's cost. The items are the same.
        Per process: DataLoader workers (restarted each epoch) do not keep it.
        Where the file's measurement cache holds every record measured
        (``benchmarks/diagnosis.py --measured``, :mod:`datasets.measured_store`),
        the records are read from there instead, even in the first epoch: the
        same values, shared by every loader of the process.
    order_domain : bool
        Resample each record to the carrier angle first (see the module
        docstring).
    samples_per_rev : int
        Samples per carrier revolution in the order domain (>= 2). The
        default 1024 keeps orders up to 512 of the carrier (at 1200 rpm
        input, about 1.6 kHz, above the 1 kHz band of the contribution
        labels).
    scalars : sequence of str
        Names of :data:`datasets.features.SCALARS` each item carries beside its signal (see the
        module docstring); none by default.
    record_spectrum : dict, optional
        ``nfft``, ``bins``, ``floor_db`` of the whole record's log spectrum
        each item carries (:func:`datasets.features.record_log_spectrum`; see the module
        docstring); ``nfft`` at least the longest selected record's samples.
    healthy_reference : HealthyReference or dict, optional
        With ``record_spectrum``: each item's ``record_spectrum`` becomes
        (2, bins), the relative spectrum and the residual against the healthy
        gearbox at the record's condition (see the module docstring). Made
        with the same ``record_spectrum``, ``order_domain``, ``samples_per_rev``.
    return_dict : bool
        Items are dicts (below); when False, ``(signal, kinds)`` tuples.
    reference_channel : bool
        Each item's ``signal`` a pair (2, L): the record's window and its stored healthy
        reference's (:class:`datasets.preprocess.Preprocessor`); needs a stored
        ``healthy_reference``.
    reference_runs : int
        With a stored ``healthy_reference``: the record spectrum's residual row against
        the averaged spectrum of this many healthy runs of the record's unit at its
        condition, its own reference and those of the next records of that unit and
        condition in the files (:func:`datasets.healthy_reference.reference_runs`), each
        measured and given noise of the record's power from a stream of its own.

    Notes
    -----
    An item is a dict of tensors: ``signal`` float32 (1, L) ((2, L) with
    ``reference_channel``); ``kinds``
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
                 healthy_reference=None, return_dict: bool = True,
                 snr_on: str = "record", measure: bool = False,
                 contribution_label: str = "energy", cache_measured: bool = False,
                 noise_cut_hz: float | None = None, reference_channel: bool = False,
                 reference_runs: int = 1):
        snr_db = check_snr(snr_db)
        if contribution_label not in CONTRIBUTION_LABELS:
            raise ValueError(f"contribution_label = {contribution_label!r}: accepted one of "
                             f"{CONTRIBUTION_LABELS}")
        self.contribution_label = contribution_label
        if snr_on not in SNR_ON:
            raise ValueError(f"snr_on = {snr_on!r}: accepted one of {SNR_ON}")
        if snr_on != "record" and noise_floor is not None:
            raise ValueError(f"snr_on = {snr_on!r} with a noise_floor: accepted one of them "
                             "(both set the noise's power)")
        if (snr_on == "vibration") != (noise_cut_hz is not None):
            raise ValueError(f"noise_cut_hz = {noise_cut_hz!r} with snr_on = {snr_on!r}: "
                             "accepted a cut [Hz] with snr_on = 'vibration' only")
        self.noise_cut_hz = noise_cut_hz
        self._vibration = {}  # record -> its true reference's power above the cut
        if not isinstance(measure, bool):
            raise ValueError(f"measure = {measure!r}: accepted true or false")
        if not isinstance(cache_measured, bool):
            raise ValueError(f"cache_measured = {cache_measured!r}: accepted true or false")
        self.cache_measured = cache_measured
        self._cache = {}  # (record, is its reference) -> the encoder's IAS, float64
        if isinstance(noise_seed, bool) or not isinstance(noise_seed, (int, np.integer)) \
                or noise_seed < 0:
            raise ValueError(f"noise_seed = {noise_seed!r}: accepted an integer >= 0")
        self.table: RecordTable = read_table(paths)
        self.paths = self.table.paths
        self.fs = self.table.fs
        self.preprocessor = Preprocessor(
            fs=self.fs, order_domain=order_domain, samples_per_rev=samples_per_rev,
            length=length, crop=crop, window=window, hop=hop, normalize=normalize,
            scalars=scalars, record_spectrum=record_spectrum,
            healthy_reference=healthy_reference, reference_channel=reference_channel,
            reference_runs=reference_runs)
        """What turns each noisy record into its items (shared with CNNDiagnoser)."""
        pre = self.preprocessor
        self.scalars, self.record_spectrum = pre.scalars, pre.record_spectrum
        self.healthy_reference = pre.healthy_reference
        self.records = self._check_records(records)
        self._runs = None  # global id -> the records whose references it averages
        if pre.reference_runs > 1:  # among every record of the files: a unit stays whole
            t = self.table          # on one side of a split, and so do its healthy runs
            runs = healthy_runs_of(t.unit_group, np.column_stack(
                [t.input_speed_rpm, t.load_torque]), pre.reference_runs, rows=self.records)
            self._runs = dict(zip(self.records.tolist(), runs, strict=True))
        if self.records.size:  # every condition the settings need is known, before work
            pre.check_conditions(np.column_stack([self.table.input_speed_rpm[self.records],
                                                  self.table.load_torque[self.records]]))
        self.snr_on, self.measure = snr_on, measure
        if noise_cut_hz is not None and not 0 < noise_cut_hz < self.fs / 2:
            raise ValueError(f"noise_cut_hz = {noise_cut_hz!r}: accepted 0 < Hz < fs / 2 = "
                             f"{self.fs / 2:g}")
        for needs, name in ((snr_on in ("reference", "vibration"), f"snr_on = {snr_on!r}"),
                            (pre.stored_reference, "healthy_reference = stored")):
            lacking = [str(p) for p, has in zip(self.paths, self.table.has_references,
                                                strict=True) if not has]
            if needs and lacking:
                raise ValueError(f"{name}: {lacking} hold no references "
                                 "(made with dataset.reference=false, or before schema 2); "
                                 "accepted files with references")
        self._encoders = [FileEncoder.of_file(p) for p in self.paths] if measure else None
        if measure and cache_measured and self.records.size:
            # read here, in the process that makes the DataLoader, so that its forked
            # workers share the arrays instead of each reading them again every epoch
            for path, encoder in zip(self.paths, self._encoders, strict=True):
                for name in ("signals", "references") if pre.stored_reference \
                        else ("signals",):
                    cached_measured(path, encoder, name)
        self.noise_floor = noise_floor
        self._noise_power = {}  # record id -> the floor's power at its condition
        if noise_floor is not None and self.records.size:
            powers = noise_floor.at(np.column_stack([self.table.input_speed_rpm[self.records],
                                                     self.table.load_torque[self.records]]))
            self._noise_power = dict(zip(self.records.tolist(), powers.tolist(), strict=True))
        self.crop, self.normalize = pre.crop, pre.normalize
        self.snr_db = snr_db
        self.noise_seed, self.epoch = int(noise_seed), 0
        self.order_domain, self.samples_per_rev = pre.order_domain, pre.samples_per_rev
        self.return_dict = bool(return_dict)
        self._files: list = [None] * len(self.paths)
        self._pid: int | None = None

        self.record_lengths = self._record_lengths()
        """Samples of each selected record in the item's domain, before cropping: of the
        stored record, to which the noisy one is fitted (see the module docstring)."""
        shortest = int(self.record_lengths.min()) if self.records.size else None
        unit = pre.unit
        if self.record_spectrum and self.records.size \
                and self.record_lengths.max() > self.record_spectrum["nfft"]:
            raise ValueError(f"record_spectrum.nfft = {self.record_spectrum['nfft']}: the "
                             f"longest selected record spans {int(self.record_lengths.max())} "
                             f"{unit}; accepted nfft >= that")
        length, window, hop = pre.length, pre.window, pre.hop
        if length is not None:
            if shortest is not None and length > shortest:
                raise ValueError(f"length = {length}: accepted 1 <= length <= {shortest} "
                                 f"({unit} of the shortest selected record)")
        self.length = length
        segment = np.full(self.records.size, length, np.int64) if length is not None \
            else self.record_lengths
        if window is not None:
            limit = int(segment.min()) if segment.size else None
            if limit is not None and window > limit:
                raise ValueError(f"window = {window}: accepted 1 <= window <= {limit} "
                                 f"({unit} of the shortest selected record"
                                 f"{' after cropping to length' if length else ''})")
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
                        lengths[start + j] = angle_samples(x, self.fs, self.samples_per_rev)
            out[where] = lengths[inverse]
        return out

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
        state["_cache"] = {}  # each process measures its own: not shipped to workers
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

    def read_reference(self, record: int) -> np.ndarray:
        """The healthy reference of one global record id [rad/s], float64."""
        file, row = self.table.locate([record])
        stored = self._file(int(file[0]))["references"][int(row[0])]
        return stored.astype(np.float64) + self.table.nominal_speed[record]

    def _encoded(self, record: int, x: np.ndarray, seed) -> np.ndarray:
        """``x`` (the record's or its reference's true IAS) as the encoder measures it."""
        if not self.measure:
            return x
        key = (int(record), seed is self.table.reference_encoder_seed)
        if key in self._cache:
            return self._cache[key]
        file, row = (int(v[0]) for v in self.table.locate([record]))
        if self.cache_measured:  # the file's whole measurement, where its cache holds it
            stored = cached_measured(self.paths[file], self._encoders[file],
                                     "references" if key[1] else "signals")
            if stored is not None:
                return stored[row]
        out = self._encoders[file].measure(
            x, self.fs, self.table.unit[record], self.table.nominal_speed[record], seed[record])
        if self.cache_measured:  # the encoder is deterministic: noise comes after it
            self._cache[key] = out
        return out

    def measured(self, record: int) -> tuple[np.ndarray, np.ndarray]:
        """The clean IAS of a global record id and the IAS as measured (with ``measure``,
        by the encoder; with ``snr_db``, noise added) [rad/s]."""
        clean, x, _ = self._measured(record)
        return clean, x

    def _measured(self, record: int) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """:meth:`measured`, and with a stored healthy reference, the reference as
        measured (the encoder, then noise of the record's power at its SNR)."""
        clean = self.read_record(record)
        x = self._encoded(record, clean, self.table.encoder_seed)
        reference = None
        if self.preprocessor.stored_reference:
            reference = self._encoded(record, self.read_reference(record),
                                      self.table.reference_encoder_seed)
        if self.snr_db is None:
            if self._runs is not None:
                reference = np.stack([reference] + [self._reference_run(j)
                                                    for j in self._runs[int(record)][1:]])
            return clean, x, reference
        rng = self._rng(record, _NOISE_STREAM)
        snr = rng.uniform(*self.snr_db) if isinstance(self.snr_db, tuple) else self.snr_db
        power = None  # add_noise's default: the record's own fluctuation power
        if self.noise_floor is not None:  # looked up once per selected record, at __init__
            power = self._noise_power.get(int(record))
            if power is None:
                power = self.noise_floor.at([[self.table.input_speed_rpm[record],
                                              self.table.load_torque[record]]])[0]
        elif self.snr_on == "reference":
            ref = reference if reference is not None else self._encoded(
                record, self.read_reference(record), self.table.reference_encoder_seed)
            power = np.mean((ref - ref.mean()) ** 2)
        elif self.snr_on == "vibration":  # the true reference's, above the cut: per record,
            power = self._vibration.get(int(record))  # once (it is the same every epoch)
            if power is None:
                power = self._vibration[int(record)] = float(vibration_power(
                    self.read_reference(record), self.fs, self.noise_cut_hz))
        if reference is not None:  # the same sensor: noise of the record's power
            of_runs = np.mean((x - x.mean()) ** 2) if power is None else power
            reference = add_noise(reference, snr, self._rng(record, _REFERENCE_NOISE_STREAM),
                                  of_runs)
            if self._runs is not None:
                reference = np.stack([reference] + [
                    add_noise(self._reference_run(j), snr,
                              self._rng(record, _REFERENCE_RUN_STREAM + m), of_runs)
                    for m, j in enumerate(self._runs[int(record)][1:], start=1)])
        return clean, add_noise(x, snr, rng, power), reference

    def _reference_run(self, record: int) -> np.ndarray:
        """Another record's healthy reference as measured (one of a record's runs)."""
        return self._encoded(int(record), self.read_reference(int(record)),
                             self.table.reference_encoder_seed)

    def signal(self, index: int) -> np.ndarray:
        """The signal of item ``index`` as a float64 array (L,), or (2, L) with
        ``reference_channel`` (see the module docstring)."""
        return self._item(index)[0]

    def _item(self, index: int) -> tuple[np.ndarray, dict]:
        """Item ``index``'s signal, float64 (L,) or (2, L), and what it carries beside it."""
        position, w = (int(v) for v in self.item_index[index])
        record = int(self.records[position])
        _, measured, reference = self._measured(record)
        pre = self.preprocessor
        prepared = pre.record(measured, (self.table.input_speed_rpm[record],
                                         self.table.load_torque[record]),
                              n_samples=int(self.record_lengths[position]),
                              reference=reference)
        rng = self._rng(record, _CROP_STREAM) if self.crop == "random" else None
        start = pre.starts(prepared.signal.size, rng)[w]
        return pre.cut(prepared.signal, int(start), reference=prepared.reference), \
            prepared.extras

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
        x, extras = self._item(index)
        x = x.astype(np.float32)
        signal = torch.from_numpy(x if x.ndim == 2 else x[None, :])  # (channels, L)
        kinds = torch.from_numpy(t.kinds[record].astype(np.float32))
        if not self.return_dict:
            return signal, kinds
        item = {
            "signal": signal,
            "kinds": kinds,
            "class_id": torch.tensor(int(t.class_id[record]), dtype=torch.int64),
            "contributions": torch.from_numpy(
                self._contributions[record].astype(np.float32)),
            "planet": torch.from_numpy(t.planet[record].astype(np.int64)),
            "operating": torch.tensor([t.input_speed_rpm[record], t.load_torque[record]],
                                      dtype=torch.float32),
            "record": torch.tensor(record, dtype=torch.int64),
            "window": torch.tensor(w, dtype=torch.int64),
        }
        item.update({k: torch.from_numpy(v) for k, v in extras.items()})
        return item

    @property
    def _contributions(self) -> np.ndarray:
        """The contribution label served: the energy shares or the paper's coherence."""
        t = self.table
        return t.contributions if self.contribution_label == "energy" \
            else t.contributions_coherence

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
               t.class_id[ids].astype(np.int64), "contributions": self._contributions[ids],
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
                f"snr_on={self.snr_on!r}, measure={self.measure}, "
                f"order_domain={self.order_domain}, scalars={list(self.scalars)}, "
                f"record_spectrum={self.record_spectrum})")
