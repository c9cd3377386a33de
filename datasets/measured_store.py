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

``python -m datasets.measured_store FILE [FILE ...]`` makes each file's entry ahead of a
training (what ``benchmarks/diagnosis.py --measured`` makes as it starts), so that no
training process, nor any resumption of one, measures the file again.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .measurement import FileEncoder, _read_entry, cache_folder, measurement_key

_ENTRIES: dict = {}  # the file's version -> the entry's path, or None (absent, stale)
_ARRAYS: dict = {}   # (the file's version, name) -> (n, samples) float64, or None


def _version(path) -> tuple:
    """The file as it is now: its resolved path, modification time and size, so that a
    file changed while the process runs is looked up again, not served from memory."""
    path = Path(path).resolve()
    stat = path.stat()
    return str(path), stat.st_mtime_ns, stat.st_size


def _entry(version: tuple, encoder: FileEncoder) -> Path | None:
    if version not in _ENTRIES:
        path = Path(version[0])
        entry = cache_folder(path) / f"{measurement_key(path, encoder)}.npz"
        _ENTRIES[version] = entry if entry.exists() else None
    return _ENTRIES[version]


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
    version = _version(path)
    if (version, name) not in _ARRAYS:
        entry = _entry(version, encoder)
        arrays = None
        if entry is not None:
            with h5py.File(version[0], "r") as f:
                shape = f[name].shape if name in f else None
            if shape is not None:
                arrays = _read_entry(entry, {name: shape})
        if arrays is not None:  # shared by every loader: no reader may write into it
            arrays[name].setflags(write=False)
        _ARRAYS[version, name] = None if arrays is None else arrays[name]
    return _ARRAYS[version, name]


def forget() -> None:
    """Drop what this process has read (the arrays and the entries' keys)."""
    _ENTRIES.clear()
    _ARRAYS.clear()


def main(argv=None) -> int:
    """Measure each file given and keep it in its cache (``datasets.measurement.measure_file``)."""
    import argparse

    from .measurement import measure_file
    from .store import load_arrays

    parser = argparse.ArgumentParser(description="Measure dataset files through their "
                                     "units' encoders and keep them in their caches.")
    parser.add_argument("files", nargs="+", type=Path)
    parser.add_argument("--summary", type=Path, default=None,
                        help="write where each file's measured records came from here "
                             "(JSON), once every file is done")
    args = parser.parse_args(argv)
    missing = [str(p) for p in args.files if not p.is_file()]
    if missing:
        parser.exit(2, f"measured_store: error: {', '.join(missing)}: no such file\n")
    sources = {}
    for path in args.files:
        try:
            sources[str(path)] = measure_file(load_arrays(path, references=True), path)
        except ValueError as err:
            parser.exit(2, f"measured_store: error: {err}\n")
        print(f"{path}: {sources[str(path)]}", flush=True)
    if args.summary is not None:  # written whole or not at all: a step's done file
        import json
        import os

        args.summary.parent.mkdir(parents=True, exist_ok=True)
        part = args.summary.with_name(args.summary.name + ".part")
        part.write_text(json.dumps(sources, indent=1) + "\n")
        os.replace(part, args.summary)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
