"""Checking a dataset file before any work: :func:`check_dataset_file`.

Every reader of a dataset file (the layout :func:`datasets.store.assemble` writes) checks
it here first: :func:`datasets.splits.read_table` (so :func:`datasets.splits.split_records`,
:class:`datasets.torch_dataset.IASDataset` and ``train.py``),
:func:`datasets.store.load_arrays`, ``dataset.reuse``, ``benchmarks/diagnosis.py`` and
``python -m models.diagnose``. A truncated, corrupt or foreign file is then refused with
one message, ``<path>: <what is wrong>; <what to do>``, instead of a traceback from
inside h5py halfway through the work. In order:

1. the file (:func:`open_dataset_file`): it exists, is not empty, is an HDF5 file, and
   is whole (HDF5 stores the file's length: a copy cut short is seen when it opens);
2. its ``schema_version`` is one this package reads (:func:`datasets.file_layout.schema_version`;
   a schema-1.1 file needs only the fields schema 1.1 wrote);
3. the root attributes ``schema_version``, ``fs`` (a positive number [Hz]),
   ``fault_kinds`` (this package's :data:`sim.FAULT_KINDS`, in its order: the labels'
   columns follow it), ``config`` and ``fingerprint``;
4. every dataset is there, with its shape (``signals`` 2-D, (n, n_samples); every
   per-record dataset n rows; the six-kind labels (n, 6)) and a dtype of its kind
   (``signals`` and ``references`` floating point, labels and record columns numbers,
   ``records/case`` strings);
5. the operating conditions and nominal speeds are finite, and, with ``scan_samples``,
   every sample of ``signals`` and ``references``: read in blocks of rows of about
   :data:`SCAN_BYTES`, so memory stays small and the cost is one read of the signals.
   A chunk that cannot be read (a corrupt file) is reported here too.
   :func:`read_rows` reads and checks chosen rows only (:func:`datasets.store.load_arrays`
   checks the rest without ``scan_samples`` and then the rows it reads, as it reads them).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import h5py
import numpy as np

from sim import FAULT_KINDS

from .file_layout import (
    LABEL_DTYPES,
    RECORD_COLUMNS,
    SCALAR_LABELS,
    SCHEMA2_DEFAULTS,
    SCHEMA2_VERSIONS,
    StoreError,
    schema_version,
)

REGENERATE = ("regenerate it (python -m datasets.generate with the config stored beside it, "
              "<name>.yaml)")
"""What to do with a file that is not what its writer wrote."""
ROOT_ATTRIBUTES = ("schema_version", "fs", "fault_kinds", "config", "fingerprint")
"""Root attributes every readable file holds (schema 1.1 included)."""
SCHEMA2_LABELS = ("interaction", "contributions_coherence")
"""Labels schema 2 added; a schema-1.1 file lacks them, and the record columns of
:data:`datasets.file_layout.SCHEMA2_DEFAULTS` (see
:func:`datasets.file_layout.schema1_fields`)."""
SCAN_BYTES = 16 * 2**20
"""About how many bytes of samples the scan for NaN holds at once."""
NUMBERS, INTEGERS, FLOATS = "biuf", "biu", "f"
"""numpy dtype kinds accepted for numbers, integers, floating point."""


class DatasetFileError(StoreError, ValueError):
    """A dataset file that cannot be read as one: the message names the file and what is
    wrong."""


def open_dataset_file(path) -> h5py.File:
    """Open a dataset file read-only; step 1 of :func:`check_dataset_file` (no other).

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist (the message names it).
    DatasetFileError
        For an empty file, a file that is not HDF5 (whatever its suffix), a truncated
        one, or any other HDF5 file that cannot be opened.
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: does not exist, so it is not a finished dataset "
                                "file; check the path, or write one with python -m "
                                "datasets.generate")
    if not path.is_file():
        raise DatasetFileError(f"{path}: not a file (a directory?); accepted a dataset file")
    size = path.stat().st_size
    if size == 0:
        raise DatasetFileError(f"{path}: an empty file (0 bytes), not a dataset file: never "
                               f"written, or its copy failed; copy it again or {REGENERATE}")
    try:
        return h5py.File(path, "r")
    except OSError as err:
        raise DatasetFileError(_open_failure(path, size, err)) from None


def _open_failure(path: Path, size: int, err: OSError) -> str:
    """What is wrong with a file h5py cannot open, from its error."""
    text = str(err)
    if "truncated file" in text:
        # HDF5 stores the file's length in its superblock: h5py says "eof = <bytes
        # there>, ... stored_eof = <bytes written>".
        stored = re.search(r"stored_eof\s*=\s*(\d+)", text)
        whole = f" of its {int(stored.group(1))}" if stored else ""
        return (f"{path}: truncated, {size}{whole} bytes (a copy or download cut short, or "
                f"a full disk); copy it again or {REGENERATE}")
    if not h5py.is_hdf5(path):
        return (f"{path}: cannot be read as an HDF5 file: it is not one (no HDF5 signature), "
                "whatever its suffix; check the path (a dataset file is written by python -m "
                "datasets.generate)")
    return f"{path}: cannot be read as an HDF5 file ({text}); copy it again or {REGENERATE}"


def check_dataset_file(path, *, references: bool = False, scan_samples: bool = True) -> str:
    """Check a dataset file before any work; return its schema version.

    The checks (see the module docstring) cost one read of the signals with
    ``scan_samples``, a few milliseconds without.

    Parameters
    ----------
    path : path-like
        A file written by :func:`datasets.store.assemble`.
    references : bool
        Require the healthy references (``references``).
    scan_samples : bool
        Also read every sample of ``signals`` (and ``references``) for NaN, infinite
        values and chunks that cannot be read.

    Returns
    -------
    str
        Its schema version, one of :data:`datasets.file_layout.READABLE_VERSIONS`.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist (the message names it).
    DatasetFileError
        Naming the file, what is wrong and what to do, for anything else.
    """
    with open_dataset_file(path) as f:
        return check_open_file(Path(path), f, references=references,
                               scan_samples=scan_samples)


def check_open_file(path, f: h5py.File, *, references: bool = False,
                    scan_samples: bool = True) -> str:
    """:func:`check_dataset_file` of a file already opened (steps 2 to 5)."""
    try:
        version = _version(path, f)
        _check_attributes(path, f)
        n = _check_signals(path, f, references)
        _check_columns(path, f, _layout(version), n)
        if scan_samples:
            for name in ("signals", "references"):
                if name in f:
                    _scan(path, f, name)
    except (OSError, KeyError) as err:  # an object whose header cannot be read
        raise DatasetFileError(f"{path}: cannot be read ({err}): the file is corrupt; copy "
                               f"it again or {REGENERATE}") from None
    return version


def _version(path, f: h5py.File) -> str:
    if "schema_version" not in f.attrs:
        raise DatasetFileError(
            f"{path}: no root attribute schema_version, so not a dataset file of this "
            "package (a simulation record, or another HDF5 file?); accepted a file written "
            "by python -m datasets.generate")
    try:
        return schema_version(path, f)
    except StoreError as err:
        raise DatasetFileError(str(err)) from None


def _check_attributes(path, f: h5py.File) -> None:
    missing = [name for name in ROOT_ATTRIBUTES if name not in f.attrs]
    if missing:
        raise DatasetFileError(f"{path}: lacks the root attribute(s) {', '.join(missing)}: "
                               f"not a complete dataset file; {REGENERATE}")
    fs = np.asarray(f.attrs["fs"])
    if fs.shape != () or fs.dtype.kind not in NUMBERS or not np.isfinite(fs) or fs <= 0:
        raise DatasetFileError(f"{path}: root attribute fs = {f.attrs['fs']!r}: accepted "
                               f"the sampling rate, a number > 0 [Hz]; {REGENERATE}")
    for name in ("config", "fingerprint"):
        if not isinstance(f.attrs[name], (str, bytes)):
            raise DatasetFileError(f"{path}: root attribute {name} is a "
                                   f"{type(f.attrs[name]).__name__}: accepted a string; "
                                   f"{REGENERATE}")
    try:
        kinds = json.loads(f.attrs["fault_kinds"])
    except (TypeError, ValueError):
        kinds = f.attrs["fault_kinds"]
    if not isinstance(kinds, list) or kinds != list(FAULT_KINDS):
        raise DatasetFileError(
            f"{path}: root attribute fault_kinds = {kinds!r}, but this package's kinds are "
            f"{list(FAULT_KINDS)} (the labels' columns follow them); {REGENERATE}")


def _dataset(path, f: h5py.File, name: str) -> h5py.Dataset:
    obj = f.get(name)
    if not isinstance(obj, h5py.Dataset):
        raise DatasetFileError(f"{path}: {name} is a {type(obj).__name__}, not a dataset: "
                               f"not a complete dataset file; {REGENERATE}")
    return obj


def _check_dtype(path, ds: h5py.Dataset, kinds: str, accepted: str) -> None:
    if ds.dtype.kind not in kinds:
        raise DatasetFileError(f"{path}: {ds.name.lstrip('/')} has dtype {ds.dtype}: accepted "
                               f"{accepted}; {REGENERATE}")


def _check_signals(path, f: h5py.File, references: bool) -> int:
    """Check ``signals`` (and ``references``); the number of records."""
    if "signals" not in f:
        raise DatasetFileError(f"{path}: lacks signals: not a complete dataset file; "
                               f"{REGENERATE}")
    signals = _dataset(path, f, "signals")
    if signals.ndim != 2:
        raise DatasetFileError(f"{path}: signals has shape {signals.shape}: accepted 2-D, "
                               f"(records, samples); {REGENERATE}")
    _check_dtype(path, signals, FLOATS, "floating point [rad/s]")
    if "references" in f:
        refs = _dataset(path, f, "references")
        if refs.shape != signals.shape:
            raise DatasetFileError(f"{path}: references has shape {refs.shape}: accepted "
                                   f"signals' shape {signals.shape}; {REGENERATE}")
        _check_dtype(path, refs, FLOATS, "floating point [rad/s]")
    elif references:
        raise DatasetFileError(f"{path}: holds no references (made with dataset.reference="
                               "false, or before schema 2); accepted references=False, or a "
                               "file made with dataset.reference=true")
    return int(signals.shape[0])


def _layout(version: str) -> dict[str, tuple[tuple[int, ...], str, str]]:
    """``name -> (shape after the n rows, dtype kinds, what they are)`` of every
    per-record dataset a file of ``version`` holds besides the signals."""
    new = version in SCHEMA2_VERSIONS
    per_kind = (len(FAULT_KINDS),)
    out = {f"labels/{k}": (() if k in SCALAR_LABELS else per_kind, NUMBERS, "numbers")
           for k in LABEL_DTYPES if new or k not in SCHEMA2_LABELS}
    out.update({f"operating/{k}": ((), NUMBERS, "numbers")
                for k in ("input_speed_rpm", "load_torque")})
    out.update({f"records/{k}": ((), NUMBERS, "numbers")
                for k in RECORD_COLUMNS if new or k not in SCHEMA2_DEFAULTS})
    out["records/index"] = ((), INTEGERS, "integers")
    out["records/case"] = ((), "OSU", "strings (JSON)")
    return out


def _check_columns(path, f: h5py.File, layout: dict, n: int) -> None:
    missing = [name for name in layout if name not in f]
    if missing:
        raise DatasetFileError(f"{path}: lacks {', '.join(missing)}: not a complete dataset "
                               f"file; {REGENERATE}")
    for name, (tail, kinds, accepted) in layout.items():
        ds = _dataset(path, f, name)
        if ds.shape != (n, *tail):
            raise DatasetFileError(f"{path}: {name} has shape {ds.shape}: accepted "
                                   f"{(n, *tail)}, a row for each of the {n} records in "
                                   f"signals; {REGENERATE}")
        _check_dtype(path, ds, kinds, accepted)
    for name in ("operating/input_speed_rpm", "operating/load_torque",
                 "records/nominal_speed"):
        values = f[name][:]
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raise DatasetFileError(f"{path}: {name} of row {bad[0]} "
                                   f"({_record(f, bad[0])}) is {values[bad[0]]}: accepted a "
                                   f"finite number; {REGENERATE}")


def _record(f: h5py.File, row: int) -> str:
    return f"records/index {int(f['records/index'][row])}"


def _scan(path, f: h5py.File, name: str) -> None:
    """Every sample of ``f[name]`` finite and readable, a block of rows at a time."""
    read_rows(path, f, name, keep=False)


def read_rows(path, f: h5py.File, name: str, rows=None, *, keep: bool = True):
    """Rows of a 2-D dataset of samples (``signals``, ``references``), each checked finite
    and readable as :func:`check_dataset_file`'s scan checks every row.

    Only the rows asked for are read: each run of consecutive rows as one slice, in
    blocks of about :data:`SCAN_BYTES`.

    Parameters
    ----------
    path : path-like
        The file's name, for the messages.
    f : h5py.File
        The file, open.
    name : str
        The dataset, (n, n_samples).
    rows : array_like of int, optional
        Distinct rows in increasing order; all if None.
    keep : bool
        Return the rows read; else only check them (one block in memory at a time).

    Returns
    -------
    numpy.ndarray or None
        ``(len(rows), n_samples)`` in the dataset's dtype, with ``keep``.

    Raises
    ------
    DatasetFileError
        Naming the file, the first bad row and its record, for a row that holds NaN or
        infinite samples or cannot be read.
    """
    ds = f[name]
    n, m = ds.shape
    rows = np.arange(n) if rows is None else np.asarray(rows, dtype=np.int64)
    out = np.empty((rows.size, m), ds.dtype) if keep else None
    if not rows.size * m:
        return out
    per_block = max(1, SCAN_BYTES // (m * ds.dtype.itemsize))
    buffer = None if keep else np.empty((min(per_block, rows.size), m), ds.dtype)
    runs = np.flatnonzero(np.diff(rows) != 1) + 1  # where a run of consecutive rows starts
    for first, stop in zip(np.r_[0, runs], np.r_[runs, rows.size], strict=True):
        for at in range(int(first), int(stop), per_block):
            size = min(per_block, int(stop) - at)
            block = out[at:at + size] if keep else buffer[:size]
            _read_block(path, f, ds, name, block, int(rows[at]))
    return out


def _read_block(path, f: h5py.File, ds: h5py.Dataset, name: str, block: np.ndarray,
                start: int) -> None:
    """Read rows ``start:start + len(block)`` of ``ds`` into ``block``, and check them."""
    m = block.shape[1]
    try:
        ds.read_direct(block, np.s_[start:start + len(block)])
    except OSError as err:
        row = _unreadable_row(ds, start, start + len(block))
        raise DatasetFileError(
            f"{path}: {name} row {row} ({_record(f, row)}) cannot be read ({err}): the "
            f"file is corrupt; copy it again or {REGENERATE}") from None
    finite = np.isfinite(block).all(axis=1)
    if not finite.all():
        k = int(np.argmin(finite))
        nan = int(np.isnan(block[k]).sum())
        what = f"{nan} NaN" if nan else f"{int(np.isinf(block[k]).sum())} infinite"
        raise DatasetFileError(
            f"{path}: {name} row {start + k} ({_record(f, start + k)}) holds {what} "
            f"samples of {m}: the generator writes finite records only, so the file "
            f"was altered or is corrupt; {REGENERATE}")


def _unreadable_row(ds: h5py.Dataset, start: int, stop: int) -> int:
    """The first row of ``start:stop`` that cannot be read (``start`` if each can)."""
    for row in range(start, stop):
        try:
            ds[row]
        except OSError:
            return row
    return start
