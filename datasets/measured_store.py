"""A file's measured records as its cache holds them, read once per process.

:func:`datasets.measurement.measure_file` (``benchmarks/diagnosis.py --measured``) keeps
every record of a file as its unit's encoder measures it in ``<file>.measured/<key>.npz``.
A loader that measures (:class:`datasets.torch_dataset.IASDataset` with ``measure`` and
``cache_measured``) reads its records from there when the entry is present and current,
instead of running the encoder on each record in its first epoch; the rows are the
encoder's output bit for bit, since the entry was made by the same code (its key hashes
the file, the encoder's settings and the measuring source). The arrays are shared by
every loader of the process (a training's train, validation and test loaders), and a
forked DataLoader worker shares them too; an absent or stale entry just leaves the
loader measuring, as before.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .measurement import FileEncoder, _read_entry, cache_folder, measurement_key

_ENTRIES: dict = {}  # resolved path -> the entry's path, or None (absent, stale)
_ARRAYS: dict = {}   # (resolved path, name) -> (n, samples) float64, or None


def _entry(path: Path, encoder: FileEncoder) -> Path | None:
    if path not in _ENTRIES:
        entry = cache_folder(path) / f"{measurement_key(path, encoder)}.npz"
        _ENTRIES[path] = entry if entry.exists() else None
    return _ENTRIES[path]


def cached_measured(path, encoder: FileEncoder, name: str) -> np.ndarray | None:
    """Every row of a file's ``name`` (``"signals"`` or ``"references"``) as measured
    [rad/s], (n, samples) float64, from its cache entry; None where the file has no
    current entry (or it cannot be read).

    Parameters
    ----------
    path : path-like
        The dataset file.
    encoder : FileEncoder
        Its measurement chain (:meth:`FileEncoder.of_file`), which the entry's key names.
    name : str
        ``"signals"`` (the records) or ``"references"`` (their healthy references).
    """
    import h5py

    if name not in ("signals", "references"):
        raise ValueError(f"name = {name!r}: accepted 'signals' or 'references'")
    path = Path(path).resolve()
    if (path, name) not in _ARRAYS:
        entry = _entry(path, encoder)
        arrays = None
        if entry is not None:
            with h5py.File(path, "r") as f:
                shape = f[name].shape if name in f else None
            if shape is not None:
                arrays = _read_entry(entry, {name: shape})
        _ARRAYS[path, name] = None if arrays is None else arrays[name]
    return _ARRAYS[path, name]


def forget() -> None:
    """Drop what this process has read (the arrays and the entries' keys)."""
    _ENTRIES.clear()
    _ARRAYS.clear()
