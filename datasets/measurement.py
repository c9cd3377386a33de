"""The loader's measurement: a stored record's true IAS as its unit's encoder reads it.

A dataset file stores the true carrier IAS (``signals``, ``references``). The
measured IAS is made when it is read, from what the file holds: the encoder of its
stored config (``dataset.encoder``, a :class:`sim.encoder.Encoder`), its unit's
encoder (``records/unit``: the line errors and the angle the disc is mounted at, each
drawn once per unit, :func:`datasets.units.unit_line_errors` and
:func:`datasets.units.unit_mounting_angle`) and the record's jitter seed
(``records/encoder_seed``, or ``records/reference_encoder_seed`` for its reference):

    sim.encoder.measure(ias, fs, encoder, line_errors=<the unit's>,
                        rng=numpy.random.default_rng(encoder_seed), theta0=theta0)

with ``theta0`` the carrier's angle at the record's start from the disc's line 0: the
disc's mounting angle plus the carrier's nominal angle at the end of the settle time,
``nominal_speed * settle_time`` (the settle transient's own angle, a few 1e-5 rad, is
left out), modulo 2 pi. So a unit's line errors meet the gearbox at the same angles in
every record it has, and the counter's phase to the pulses follows the record.

A whole file measured at once (:func:`measure_file`, ``benchmarks/diagnosis.py
--measured``) is kept on disk beside it, in ``<file>.measured/<key>.npz``: the key
(:func:`measurement_key`) hashes the file's bytes, the encoder's settings
(:meth:`FileEncoder.settings`) and the source of the measuring code, so a changed file,
encoder or code misses it and is measured again (the new entry then replaces the old).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .encoder_config import encoder_of

CACHE_SUFFIX = ".measured"
"""``<file><CACHE_SUFFIX>/``: the folder of a file's measured records (:func:`measure_file`)."""
MEASURED = ("signals", "references")
"""The arrays of :func:`datasets.store.load_arrays` that :func:`measure_file` measures."""


@dataclass
class FileEncoder:
    """The measurement chain of one dataset file.

    Parameters
    ----------
    config : datasets.schema.GenerateConfig
        The file's stored config (:func:`datasets.healthy_reference.stored_config`).
    """

    config: object
    encoder: object = field(init=False)
    _line_errors: dict = field(init=False, default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        self.encoder = encoder_of(self.config)
        if self.encoder is None:
            raise ValueError("measure = True: the file's config has no dataset.encoder "
                             "(null); accepted files made with an encoder")
        if self.encoder.output != "time":
            raise ValueError(f"measure = True: the file's dataset.encoder.output is "
                             f"{self.encoder.output!r}; accepted 'time' (records at fs; the "
                             "order domain is the loader's order_domain option)")

    @classmethod
    def of_file(cls, path) -> FileEncoder:
        """The measurement chain of a dataset file (schema 2, made with an encoder)."""
        from .healthy_reference import stored_config

        try:
            config = stored_config(Path(path))
        except Exception as err:  # a file without a generator config (synthetic, foreign)
            raise ValueError(f"measure = True: {path} holds no generator config the encoder "
                             f"can be read from ({type(err).__name__}: {err})") from None
        return cls(config)

    def line_errors(self, unit: int) -> np.ndarray:
        """The line errors of a unit's encoder [rad] (drawn once, then kept)."""
        from .units import unit_line_errors

        unit = int(unit)
        if unit not in self._line_errors:
            self._line_errors[unit] = unit_line_errors(self.config, unit)
        return self._line_errors[unit]

    def theta0(self, unit: int, nominal_speed: float) -> float:
        """The carrier's angle from line 0 at the record's start [rad]."""
        from .units import unit_mounting_angle

        settle = self.config.base_case().signal.settle_time
        return float((unit_mounting_angle(self.config, int(unit))
                      + nominal_speed * settle) % (2 * math.pi))

    def measure(self, ias, fs: float, unit: int, nominal_speed: float,
                encoder_seed: int) -> np.ndarray:
        """The measured IAS [rad/s] of a record's true IAS ``ias`` at ``fs`` [Hz]."""
        from sim.encoder import measure

        m = measure(ias, fs, self.encoder, line_errors=self.line_errors(unit),
                    rng=np.random.default_rng(int(encoder_seed)),
                    theta0=self.theta0(unit, nominal_speed))
        return m.ias

    def settings(self) -> dict:
        """What the measurement depends on besides each record's own columns: the
        encoder's fields, the dataset seed (each unit's line errors and mounting angle)
        and the settle time (the carrier's angle at the record's start)."""
        return {"encoder": dataclasses.asdict(self.encoder),
                "seed": int(self.config.dataset.seed),
                "settle_time": float(self.config.base_case().signal.settle_time)}


def file_digest(path, block: int = 2**20) -> str:
    """The SHA-256 of a file's bytes (hex)."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        while chunk := fh.read(block):
            digest.update(chunk)
    return digest.hexdigest()


def _code_digest() -> str:
    """The SHA-256 of the source that measures: :mod:`sim.encoder`, this module, the
    units' line errors and the encoder's config."""
    import sim.encoder

    from . import encoder_config, units

    digest = hashlib.sha256()
    for module in (sim.encoder, encoder_config, units):
        digest.update(Path(module.__file__).read_bytes())
    digest.update(Path(__file__).read_bytes())
    return digest.hexdigest()


def measurement_key(path, encoder: FileEncoder) -> str:
    """The key of a file's measured records: 32 hex digits of the hash of the file's
    bytes (:func:`file_digest`), ``encoder.settings()`` and the measuring code."""
    content = {"file": file_digest(path), "encoder": encoder.settings(),
               "code": _code_digest()}
    return hashlib.sha256(json.dumps(content, sort_keys=True).encode()).hexdigest()[:32]


def cache_folder(path) -> Path:
    """``<path>.measured/``, where :func:`measure_file` keeps a file's measured records."""
    path = Path(path)
    return path.with_name(path.name + CACHE_SUFFIX)


def measure_file(data: dict, path, *, encoder: FileEncoder | None = None,
                 cache: bool = True) -> str:
    """Replace the true IAS of ``data`` by what each record's unit's encoder measures.

    ``data`` is :func:`datasets.store.load_arrays` of every row of ``path``, in order;
    its ``signals`` and (where it has them) ``references`` are replaced, each record by
    :meth:`FileEncoder.measure` with its unit, nominal speed and jitter seed
    (``records/encoder_seed``, ``records/reference_encoder_seed``), as the loader's
    ``measure`` serves them.

    Parameters
    ----------
    data : dict
        :func:`datasets.store.load_arrays` of the whole file.
    path : path-like
        The dataset file.
    encoder : FileEncoder, optional
        The measurement chain; by default the file's own (:meth:`FileEncoder.of_file`).
    cache : bool
        Read the measured records from ``<path>.measured/<key>.npz``
        (:func:`cache_folder`, :func:`measurement_key`) when they are there; otherwise
        measure them and write them there (float64: 8 bytes a sample), replacing the
        folder's other entries (a file, encoder or code since changed). A folder that
        cannot be written leaves the records measured, uncached.

    Returns
    -------
    str
        Where the measured records came from: ``"measured"``, ``"read <entry>"``,
        ``"measured, cached in <entry>"`` or ``"measured, not cached (<why>)"``.

    Raises
    ------
    ValueError
        For a file whose config has no usable encoder, or ``data`` that is not every row
        of the file in order.
    """
    import h5py

    encoder = FileEncoder.of_file(path) if encoder is None else encoder
    names = [name for name in MEASURED if name in data]
    with h5py.File(path, "r") as f:
        if not np.array_equal(np.asarray(data["index"]), f["records/index"][:]):
            raise ValueError(f"{path}: accepted the arrays of every row of the file, in "
                             "order (datasets.store.load_arrays(path))")
        nominal = f["records/nominal_speed"][:]
        seeds = {"signals": f["records/encoder_seed"][:],
                 "references": f["records/reference_encoder_seed"][:]}
    entry = None
    if cache:
        entry = cache_folder(path) / f"{measurement_key(path, encoder)}.npz"
        stored = _read_entry(entry, {name: data[name].shape for name in names})
        if stored is not None:
            data.update(stored)
            return f"read {entry}"
    measured = {name: np.stack([
        encoder.measure(x, data["fs"], int(u), float(w), int(s))
        for x, u, w, s in zip(data[name], data["unit"], nominal, seeds[name], strict=True)])
        for name in names}
    data.update(measured)
    if entry is None:
        return "measured"
    try:
        _write_entry(entry, measured)
    except OSError as err:  # read-only, full: the cache only saves time
        return f"measured, not cached ({err})"
    return f"measured, cached in {entry}"


def _read_entry(entry: Path, shapes: dict) -> dict | None:
    """The arrays of a cache entry, or None when it is absent, unreadable or lacks one of
    ``shapes`` (name -> shape)."""
    try:
        with np.load(entry) as z:
            if any(name not in z.files for name in shapes):
                return None
            out = {name: z[name] for name in shapes}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile):  # absent, or cut short
        return None
    return out if all(out[k].shape == shape for k, shape in shapes.items()) else None


def _write_entry(entry: Path, arrays: dict) -> None:
    """Write a cache entry atomically, then remove the folder's other entries."""
    entry.parent.mkdir(parents=True, exist_ok=True)
    tmp = entry.with_name(f".{entry.stem}.{os.getpid()}.tmp.npz")
    try:
        np.savez(tmp, **arrays)
        os.replace(tmp, entry)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    for other in entry.parent.glob("*.npz"):
        if other != entry and not other.name.startswith("."):  # not another's .tmp
            other.unlink(missing_ok=True)
