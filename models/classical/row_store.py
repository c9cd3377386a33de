"""Per-record readings kept on disk, so that runs over the same records compute each once.

A classical baseline's features of a record (the trees' line levels, the spectrum
trees' pooled spectrum, the coherence baseline's coherences) depend on that record
alone, with its reference and operating condition, and on the reader's settings; what
a fold changes is which records are fitted on and which are scored. A benchmark that
scores the same 10,000 records at six SNRs on five folds and a split by operating
condition would read every record six times over. :class:`RowStore` keeps each row
under a digest of what it is made of (the reader's settings, the sampling rate, the
record's samples, its reference's and its condition: the noise a record carries is
in its samples, so each SNR's draw is its own row), so a second run reads what the
first computed, bit for bit.

Rows are written one file each, atomically (a temporary file renamed), so that two
runs sharing a store at once can only compute a row twice, never read half of one.
The rows of a store are those of the code that computed them: the settings' folder is
named also by a digest of the source of the packages a reading runs (:data:`CODE`), so
that a change there starts a new folder rather than reading stale rows.
"""

from __future__ import annotations

import functools
import hashlib
import importlib
import json
import os
import tempfile
from pathlib import Path

import numpy as np

from models.base import Records

CODE = ("sim", "models", "datasets")
"""The packages whose source names a store's folders (a reading runs their code)."""


@functools.cache
def code_digest() -> str:
    """A digest of the source of :data:`CODE`'s every ``.py`` file, path and text."""
    parts = []
    for package in CODE:
        root = Path(importlib.import_module(package).__file__).parent
        for path in sorted(root.rglob("*.py")):
            parts += [path.relative_to(root.parent).as_posix().encode(), path.read_bytes()]
    return _digest(*parts)


def _digest(*parts: bytes) -> str:
    h = hashlib.blake2b(digest_size=20)
    for part in parts:
        h.update(len(part).to_bytes(8, "little"))
        h.update(part)
    return h.hexdigest()


def _array_bytes(a) -> bytes:
    a = np.ascontiguousarray(a)
    return f"{a.dtype.str}{a.shape}".encode() + a.view(np.uint8).tobytes()


def row_digests(records: Records) -> list[str]:
    """One digest per record of what a reading of it reads: the sampling rate, its
    samples, its reference's (if any) and its operating condition (if any)."""
    fs = repr(float(records.fs)).encode()
    out = []
    for i in range(len(records)):
        ref = b"none" if records.references is None else _array_bytes(records.references[i])
        op = b"none" if records.operating is None else _array_bytes(records.operating[i])
        out.append(_digest(fs, _array_bytes(records.signals[i]), ref, op))
    return out


class RowStore:
    """A folder of per-record readings, one sub-folder per reader's settings.

    Parameters
    ----------
    folder : path
        Where the rows live; made when the first row is written.
    """

    def __init__(self, folder):
        self.folder = Path(folder)

    def _settings_folder(self, settings: str) -> Path:
        return self.folder / _digest(settings.encode(), code_digest().encode())

    def read(self, settings: str, records: Records, compute) -> tuple[np.ndarray, dict]:
        """Every record's row, those not stored computed by ``compute`` and stored.

        Parameters
        ----------
        settings : str
            Everything but the records that the reading depends on (a ``repr`` of the
            reader's settings); readings under other settings never mix.
        records : Records
        compute : callable
            ``compute(some_records) -> (rows, meta)``: one row per record (an array whose
            first axis is the records) and what describes the rows (JSON: e.g. the
            feature names), the same for every call under these settings.

        Returns
        -------
        rows : ndarray
            (n, ...) in the records' order.
        meta : dict
            ``compute``'s meta, as stored with the first rows.
        """
        where = self._settings_folder(settings)
        keys = row_digests(records)
        paths = [where / key[:2] / f"{key}.npy" for key in keys]
        rows: list = [np.load(p) if p.is_file() else None for p in paths]
        missing = [i for i, row in enumerate(rows) if row is None]
        meta_path = where / "meta.json"
        if missing:
            computed, meta = compute(records.subset(np.array(missing)))
            computed = np.asarray(computed)
            if computed.shape[0] != len(missing):
                raise ValueError(f"compute gave {computed.shape[0]} rows for "
                                 f"{len(missing)} records: accepted one row per record")
            for i, row in zip(missing, computed, strict=True):
                self._write(paths[i], lambda f, row=row: np.save(f, row))
                rows[i] = row
            if not meta_path.is_file():
                self._write(meta_path, lambda f: f.write(json.dumps(
                    {"settings": settings, "meta": meta}).encode()))
        stored = json.loads(meta_path.read_text()) if meta_path.is_file() else None
        if stored is not None and stored["settings"] != settings:
            raise ValueError(f"{where}: holds readings of other settings (a digest "
                             "collision): remove the folder")
        meta = stored["meta"] if stored else {}
        if not rows:
            return np.zeros((0,)), meta
        return np.stack(rows), meta

    @staticmethod
    def _write(path: Path, write) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as f:
                write(f)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
