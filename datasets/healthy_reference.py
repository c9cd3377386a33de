"""The healthy gearbox's spectrum at each operating condition: a baseline to read records against.

Inner-race waviness on a planet bearing sits in the frame where the load zone
stands still, so it mostly rescales lines the healthy bearing already makes;
their level also follows the load and the speed. A spectrum relative to the
record's own power hides that; the record's absolute spectrum against the
healthy gearbox's at the same condition shows it (``experiments/level_probe.py``:
inner-race waviness AUROC 0.876 -> 0.936 clean, 0.791 -> 0.900 at 0 dB for
gradient-boosted trees on the benchmark's training split).

:class:`HealthyReference` holds, per operating condition (input speed [rpm],
load torque [N m]), the absolute log power spectrum of the healthy gearbox,
prepared as the records are (the same periodogram, the same order-domain
resampling), and gives a record's :meth:`~HealthyReference.residual`
against it. :meth:`HealthyReference.of_files` builds one by simulating the
healthy gearbox of a dataset file's stored config at each condition its
records hold: no record is read, so no split's labels or signals enter it,
and a condition no training record has (the operating split's fastest
speeds) still has its baseline, as a plant measures its healthy machine at
each condition it runs at. The simulator is deterministic, so this baseline
equals the file's healthy records at that condition (a test checks it); a
real machine's baseline would also carry run-to-run scatter, which this
reference does not.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .features import (
    angle_domain,
    check_record_spectrum,
    record_power,
    relative_log_spectrum,
)

MAX_CONDITIONS = 256
"""Most distinct operating conditions :meth:`HealthyReference.of_files` simulates."""


def absolute_log_spectrum(x, nfft: int, bins: int, floor_db: float = -60.0) -> np.ndarray:
    """A record's log power spectrum in dB re 1 (rad/s)^2, float64 (bins,).

    Bins 1 to ``bins`` of :func:`datasets.features.record_power` (the
    periodogram of ``record_spectrum``), floored at ``floor_db`` below the
    power of all bins but DC, as the relative spectrum is.
    """
    return _absolute_db(*record_power(x, nfft, bins), floor_db)


def _absolute_db(power, total: float, floor_db: float) -> np.ndarray:
    return 10.0 * np.log10(np.maximum(power, total * 10.0 ** (floor_db / 10.0)))


def mean_absolute_log_spectrum(runs, nfft: int, bins: int, floor_db: float = -60.0
                               ) -> np.ndarray:
    """:func:`absolute_log_spectrum` of several healthy runs (k, n) averaged: their
    periodograms' mean power, floored at ``floor_db`` below its total, in dB re 1
    (rad/s)^2. One run gives :func:`absolute_log_spectrum` of it."""
    runs = np.asarray(runs, np.float64)
    if runs.ndim == 1:
        return absolute_log_spectrum(runs, nfft, bins, floor_db)
    powers, totals = zip(*(record_power(x, nfft, bins) for x in runs), strict=True)
    return _absolute_db(np.mean(powers, axis=0), float(np.mean(totals)), floor_db)


def reference_runs(units, conditions, k: int, rows=None, exclude=None) -> np.ndarray:
    """Which records' healthy references make each record's averaged reference.

    Parameters
    ----------
    units : array_like
        (n,) each record's unit.
    conditions : array_like
        (n, c) each record's operating condition (speed [rpm], load [N m]).
    k : int
        Runs a record's reference averages (>= 1).
    rows : array_like, optional
        (m,) the positions whose runs are wanted; all when None.
    exclude : array_like, optional
        (m,) for each of ``rows`` a position none of its runs may be (a healthy run
        read as a record must not be among its reference's runs); -1: none.

    Returns
    -------
    ndarray
        (m, k) positions: each row first (its own stored reference), then the next
        records of its unit at its condition, in their order, cycling through the
        group; a group with fewer than k records (after ``exclude``) repeats its runs.
        A row that is itself excluded starts at the next one.
    """
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise ValueError(f"reference_runs = {k!r}: accepted an integer >= 1 (the healthy "
                         "runs a record's reference averages)")
    units = np.asarray(units)
    n = units.size
    conditions = np.asarray(conditions, np.float64).reshape(n, -1)
    rows = np.arange(n) if rows is None else np.asarray(rows, np.int64)
    exclude = np.full(rows.size, -1) if exclude is None else np.asarray(exclude)
    _, group = np.unique(np.column_stack([units.astype(np.float64), conditions]), axis=0,
                         return_inverse=True)
    group = group.ravel()
    members = {}
    out = np.empty((rows.size, int(k)), np.int64)
    for m, (i, skip) in enumerate(zip(rows, exclude, strict=True)):
        if group[i] not in members:
            members[group[i]] = np.flatnonzero(group == group[i])
        pool = members[group[i]]
        pool = pool[pool != skip]
        if not pool.size:
            raise ValueError(f"record {int(i)}: no healthy run of its unit at its condition "
                             "is left once its excluded one is taken out")
        at = np.searchsorted(pool, i)  # itself first, or the next one after it
        out[m] = pool[(at + np.arange(k)) % pool.size]
    return out


def stored_config(path):
    """The :class:`datasets.schema.GenerateConfig` a dataset file was made with."""
    import yaml

    from .schema import load_config
    from .splits import open_file

    with open_file(Path(path)) as f:
        return load_config(yaml.safe_load(f.attrs["config"]))


def file_conditions(path, field: str = "healthy_reference") -> np.ndarray:
    """(m, 2) the distinct input speeds [rpm] and load torques [N m] a data file's records
    hold.

    Raises
    ------
    ValueError
        For more than :data:`MAX_CONDITIONS` (conditions drawn on a grid,
        ``operating.levels > 0``, keep them few), naming ``field``.
    """
    from .splits import open_file

    with open_file(Path(path)) as f:
        conditions = np.unique(np.column_stack(
            [f["operating/input_speed_rpm"][:], f["operating/load_torque"][:]]), axis=0)
    if len(conditions) > MAX_CONDITIONS:
        raise ValueError(f"{field}: {path} holds {len(conditions)} operating conditions; "
                         f"accepted at most {MAX_CONDITIONS} (draw them on a grid: "
                         "operating.levels > 0)")
    return conditions


def join_conditions(parts, agree, field: str) -> tuple[np.ndarray, np.ndarray]:
    """Several files' ``(conditions, values)`` joined: each condition once, with its value.

    ``agree(a, b)`` says whether two files' values at one condition are the
    same healthy gearbox's; a ValueError naming ``field`` says where they are not.
    """
    conditions, values = [], []
    for part_conditions, part_values in parts:
        for condition, value in zip(part_conditions, part_values, strict=True):
            same = [k for k, known in enumerate(conditions) if np.allclose(condition, known)]
            if not same:
                conditions.append(condition)
                values.append(value)
            elif not agree(values[same[0]], value):
                raise ValueError(f"{field}: the files' configs give different healthy "
                                 f"gearboxes at ({condition[0]:g} rpm, {condition[1]:g} N m); "
                                 "accepted files of one gearbox and bearing")
    return np.asarray(conditions), np.asarray(values)


def healthy_ias(config, input_speed_rpm: float, load_torque: float) -> tuple[np.ndarray, float]:
    """The healthy gearbox of a :class:`datasets.schema.GenerateConfig` at one condition:
    its carrier IAS record [rad/s], as the generator stores one, and its sampling rate [Hz]."""
    import sim

    from .sampling import RecordSpec

    operating = sim.Operating(input_speed_rpm=float(input_speed_rpm),
                              load_torque=float(load_torque))
    case = RecordSpec(index=0, operating=operating, faults=()).case(config)
    return sim.simulate(case).carrier_ias, case.signal.fs


def prepare_signal(ias, fs: float, order_domain: bool, samples_per_rev: int) -> np.ndarray:
    """An IAS record [rad/s] in the domain of the data pipeline's spectrum
    (:class:`datasets.preprocess.Preprocessor`: the record its own angle reference)."""
    if not order_domain:
        return np.asarray(ias, np.float64)
    return angle_domain(ias, fs, samples_per_rev)


@dataclass(frozen=True)
class HealthyReference:
    """The healthy gearbox's absolute log spectrum at each operating condition.

    Parameters
    ----------
    conditions : array_like
        (m, 2) input speed [rpm] and load torque [N m] of each condition.
    spectra : array_like
        (m, bins) :func:`absolute_log_spectrum` of the healthy gearbox there [dB].
    record_spectrum : dict
        ``nfft``, ``bins``, ``floor_db`` the spectra were made with.
    order_domain : bool
        Whether the records were angle-resampled first ...
    samples_per_rev : int
        ... to this many samples per carrier revolution.
    """

    conditions: np.ndarray
    spectra: np.ndarray
    record_spectrum: dict
    order_domain: bool
    samples_per_rev: int

    def __post_init__(self):
        spec = _settle_settings(self)
        conditions = np.asarray(self.conditions, np.float64).reshape(-1, 2)
        spectra = np.asarray(self.spectra, np.float64)
        if spectra.shape != (conditions.shape[0], spec["bins"]):
            raise ValueError(f"healthy_reference.spectra has shape {spectra.shape}: accepted "
                             f"({conditions.shape[0]}, {spec['bins']}) (conditions, bins)")
        object.__setattr__(self, "conditions", conditions)
        object.__setattr__(self, "spectra", spectra)

    @property
    def span_db(self) -> float:
        """The residual's scale [dB]: |floor_db|; residuals are clipped to +- this."""
        return -self.record_spectrum["floor_db"]

    def at(self, input_speed_rpm: float, load_torque: float) -> np.ndarray:
        """The reference spectrum at one condition [dB], (bins,).

        Raises
        ------
        ValueError
            For a condition the reference does not hold, naming those it does.
        """
        hit = np.flatnonzero(np.all(np.isclose(self.conditions,
                                               [input_speed_rpm, load_torque],
                                               rtol=1e-9, atol=1e-9), axis=1))
        if not hit.size:
            known = ", ".join(f"({s:g} rpm, {t:g} N m)" for s, t in self.conditions[:8])
            more = f" and {len(self.conditions) - 8} more" if len(self.conditions) > 8 else ""
            raise ValueError(f"operating condition ({input_speed_rpm:g} rpm, {load_torque:g} "
                             f"N m): the healthy reference holds none; accepted one of "
                             f"{known}{more}")
        return self.spectra[hit[0]]

    def residual(self, x, input_speed_rpm: float, load_torque: float) -> np.ndarray:
        """A prepared record's spectrum minus the reference at its condition, float32 (bins,).

        :func:`absolute_log_spectrum` of ``x`` (resampled already when
        ``order_domain``) minus :meth:`at`, in units of :attr:`span_db`,
        clipped to [-1, 1]: 0 where the record matches the healthy gearbox.
        """
        return self._scaled(absolute_log_spectrum(x, **self.record_spectrum),
                            input_speed_rpm, load_torque)

    def rows(self, x, input_speed_rpm: float, load_torque: float) -> np.ndarray:
        """The record spectrum a network reads with this reference, float32 (2, bins).

        :func:`datasets.features.record_log_spectrum` of ``x`` and its
        :meth:`residual`, from one periodogram.
        """
        return _spectrum_rows(x, self.record_spectrum, self.at(input_speed_rpm, load_torque))

    def _scaled(self, db, input_speed_rpm: float, load_torque: float) -> np.ndarray:
        out = (db - self.at(input_speed_rpm, load_torque)) / self.span_db
        return np.clip(out, -1.0, 1.0).astype(np.float32)

    def check_matches(self, record_spectrum, order_domain: bool, samples_per_rev: int) -> None:
        """Raise ValueError unless the reference was made as these inputs are."""
        _check_made_as(self, record_spectrum, order_domain, samples_per_rev)

    def to_dict(self) -> dict:
        """Plain lists and numbers (a checkpoint's meta); :meth:`from_dict` reads it back."""
        return {"conditions": self.conditions.tolist(), "spectra": self.spectra.tolist(),
                "record_spectrum": dict(self.record_spectrum),
                "order_domain": self.order_domain, "samples_per_rev": self.samples_per_rev}

    @classmethod
    def from_dict(cls, d) -> HealthyReference:
        if isinstance(d, cls):
            return d
        if not isinstance(d, dict):
            raise ValueError(f"healthy_reference = {type(d).__name__}: accepted None, a "
                             "HealthyReference or its to_dict()")
        return cls(**d)

    @classmethod
    def simulate(cls, config, conditions, record_spectrum: dict, order_domain: bool,
                 samples_per_rev: int) -> HealthyReference:
        """Simulate the healthy gearbox of a :class:`datasets.schema.GenerateConfig` at each
        of ``conditions`` ((m, 2) [rpm], [N m]) and take its spectrum."""
        spec = check_record_spectrum(record_spectrum)
        conditions = np.asarray(conditions, np.float64).reshape(-1, 2)
        spectra = []
        for speed, load in conditions:
            ias, fs = healthy_ias(config, speed, load)
            x = prepare_signal(ias, fs, order_domain, samples_per_rev)
            if x.size > spec["nfft"]:
                raise ValueError(f"record_spectrum.nfft = {spec['nfft']}: the healthy record "
                                 f"at ({speed:g} rpm, {load:g} N m) spans {x.size} samples; "
                                 "accepted nfft >= that")
            spectra.append(absolute_log_spectrum(x, **spec))
        return cls(conditions, np.reshape(spectra, (len(conditions), spec["bins"])), spec,
                   order_domain, samples_per_rev)

    @classmethod
    def of_files(cls, paths, record_spectrum: dict, order_domain: bool,
                 samples_per_rev: int) -> HealthyReference:
        """The reference at every operating condition the records of ``paths`` hold.

        Simulated from each file's stored config (module docstring); the
        files' records give their conditions only.

        Raises
        ------
        ValueError
            For more than :data:`MAX_CONDITIONS` distinct conditions (operating
            conditions drawn on a grid, ``operating.levels > 0``, keep them few).
        """
        parts = []
        single = isinstance(paths, str) or hasattr(paths, "__fspath__")
        for path in [Path(p) for p in ([paths] if single else paths)]:
            parts.append(cls.simulate(stored_config(path), file_conditions(path),
                                      record_spectrum, order_domain, samples_per_rev))
        if len(parts) == 1:
            return parts[0]
        conditions, spectra = join_conditions(
            [(part.conditions, part.spectra) for part in parts],
            lambda a, b: np.allclose(a, b, atol=1e-6), "healthy_reference")
        return cls(conditions, spectra, parts[0].record_spectrum, order_domain,
                   samples_per_rev)


def _settle_settings(reference) -> dict:
    """Check and normalise a reference's ``record_spectrum``, ``order_domain`` and
    ``samples_per_rev`` in place (a frozen dataclass); the checked spectrum settings."""
    spec = check_record_spectrum(reference.record_spectrum)
    if spec is None:
        raise ValueError("healthy_reference.record_spectrum = None: accepted a dict of "
                         "nfft, bins, floor_db")
    object.__setattr__(reference, "record_spectrum", spec)
    object.__setattr__(reference, "order_domain", bool(reference.order_domain))
    object.__setattr__(reference, "samples_per_rev", int(reference.samples_per_rev))
    return spec


def _spectrum_rows(x, spec: dict, reference_db) -> np.ndarray:
    """The two rows a network reads, float32 (2, bins): ``x``'s relative log spectrum and
    its absolute one minus ``reference_db``, over |floor_db|, clipped to [-1, 1]."""
    power, total = record_power(x, spec["nfft"], spec["bins"])
    residual = (_absolute_db(power, total, spec["floor_db"]) - reference_db) \
        / -spec["floor_db"]
    return np.stack([relative_log_spectrum(power, total, spec["floor_db"]),
                     np.clip(residual, -1.0, 1.0).astype(np.float32)])


def _check_made_as(reference, record_spectrum, order_domain: bool, samples_per_rev: int
                   ) -> None:
    """Raise ValueError unless ``reference`` was made as these inputs are."""
    spec = check_record_spectrum(record_spectrum)
    if spec is None:
        raise ValueError("healthy_reference needs record_spectrum: accepted a "
                         "healthy_reference only with a record_spectrum")
    if spec != reference.record_spectrum:
        raise ValueError(f"healthy_reference: made with record_spectrum = "
                         f"{reference.record_spectrum}, the inputs use {spec}; accepted the "
                         "same")
    if (bool(order_domain), int(samples_per_rev)) != (reference.order_domain,
                                                      reference.samples_per_rev):
        raise ValueError(f"healthy_reference: made with order_domain = "
                         f"{reference.order_domain}, samples_per_rev = "
                         f"{reference.samples_per_rev}; the inputs use {bool(order_domain)}, "
                         f"{int(samples_per_rev)}")


@dataclass(frozen=True)
class StoredReference:
    """Each record read against its own unit's healthy run at its condition.

    Where a data file stores each record's healthy reference (schema 2,
    ``dataset.reference``: the record's unit, healthy, at its operating
    condition, with randomness of its own), that run, measured as the record
    is, is the baseline: what a plant records of each machine when it is new.
    Unlike :class:`HealthyReference` (the nominal gearbox simulated from the
    file's config), it carries the unit's own tolerances and a run's scatter.
    The reference comes with each record (:meth:`rows`), so this object holds
    only how its spectrum is made.

    Parameters
    ----------
    record_spectrum : dict
        ``nfft``, ``bins``, ``floor_db`` of the spectra.
    order_domain : bool
        Whether the records (and so their references) are angle-resampled ...
    samples_per_rev : int
        ... to this many samples per carrier revolution.
    """

    record_spectrum: dict
    order_domain: bool
    samples_per_rev: int

    def __post_init__(self):
        _settle_settings(self)

    @property
    def span_db(self) -> float:
        """The residual's scale [dB]: |floor_db|; residuals are clipped to +- this."""
        return -self.record_spectrum["floor_db"]

    def rows(self, x, reference) -> np.ndarray:
        """The record spectrum a network reads against its own reference, float32 (2, bins).

        ``x`` and ``reference``: the record and its healthy reference, both
        prepared already (resampled when ``order_domain``); ``reference`` (k, n), k
        healthy runs of the unit, gives the residual against their averaged spectrum
        (:func:`mean_absolute_log_spectrum`). Row 0 is
        :func:`datasets.features.record_log_spectrum` of ``x``; row 1 its
        :func:`absolute_log_spectrum` minus the reference's, in units of
        :attr:`span_db`, clipped to [-1, 1], as :meth:`HealthyReference.rows`.
        """
        return _spectrum_rows(x, self.record_spectrum,
                              mean_absolute_log_spectrum(reference, **self.record_spectrum))

    def check_matches(self, record_spectrum, order_domain: bool, samples_per_rev: int) -> None:
        """Raise ValueError unless the reference is made as these inputs are."""
        _check_made_as(self, record_spectrum, order_domain, samples_per_rev)

    def to_dict(self) -> dict:
        """Plain numbers (a checkpoint's meta); :func:`reference_from_dict` reads it back."""
        return {"stored": True, "record_spectrum": dict(self.record_spectrum),
                "order_domain": self.order_domain, "samples_per_rev": self.samples_per_rev}


def reference_from_dict(d) -> HealthyReference | StoredReference:
    """A healthy reference from its ``to_dict()`` (or itself): simulated or stored."""
    if isinstance(d, (HealthyReference, StoredReference)):
        return d
    if isinstance(d, dict) and d.get("stored"):
        return StoredReference(**{k: v for k, v in d.items() if k != "stored"})
    return HealthyReference.from_dict(d)
