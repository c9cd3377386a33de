"""Read one recording and what its file says about it: :func:`read_recording`.

Formats: ``.mat`` (scipy.io.loadmat; struct fields as ``struct.field``),
``.npy``, ``.npz``, ``.csv``, and HDF5 (a record of :mod:`sim.record`, a row of a
:mod:`datasets` file, or plain datasets). The sampling rate [Hz] and the shaft
speed are taken from the file where it holds them (CWRU's ``XNNNRPM``, MFPT's
``sr`` and ``rate``, our own records' case). Every failure is an
:class:`InputError` naming the file and what is wrong.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError

__all__ = ["FS_KEYS", "HZ_KEYS", "MIN_SAMPLES", "RPM_KEYS", "InputError", "Recording",
           "read_recording"]

FS_KEYS = ("fs", "sr", "sampling_rate", "sample_rate", "samplerate")
"""Names of a stored sampling rate [Hz] (case-insensitive)."""
HZ_KEYS = ("shaft_hz", "rate")
"""Names of a stored shaft speed [Hz]."""
RPM_KEYS = ("rpm", "shaft_rpm")
"""Names of a stored shaft speed [rpm]."""
MIN_SAMPLES = 64
"""Fewest samples a signal may have."""


@dataclass
class Recording:
    """One signal read from a file, with what the file says about it.

    Attributes
    ----------
    signal : ndarray
        (n,) float64 samples.
    fs : float or None
        Sampling rate [Hz], if the file holds one.
    shaft_hz : float or None
        Reference shaft speed [Hz], if the file holds one.
    speed_source : str
        Where ``shaft_hz`` comes from.
    quantity : str
        ``acceleration``, ``ias`` [rad/s] or ``signal`` (unknown).
    file, variable : str
        The file and what was read from it.
    case : sim.Case or None
        For our own records: the gearbox and bearing they were made with.
    operating : tuple of float or None
        For a row of a dataset file: its operating condition, (input speed [rpm], load
        torque [N m]).
    reference : ndarray or None
        For a row of a dataset file, where asked (``read_recording(..., reference=True)``)
        and the file holds one: the row's stored healthy reference [rad/s], its unit's
        healthy IAS at the row's condition, as many samples as ``signal``.
    measured : bool or None
        For a row of a dataset file: True where ``signal`` and ``reference`` are the IAS
        its unit's encoder measures of the stored true IAS (``read_recording(...,
        measure=True)``), False where they are the stored true IAS; None for any other
        recording (read as given).
    """

    signal: np.ndarray
    fs: float | None
    shaft_hz: float | None
    speed_source: str
    quantity: str
    file: str
    variable: str
    case: object = None
    operating: tuple[float, float] | None = None
    reference: np.ndarray | None = None
    measured: bool | None = None


def _scalar(value):
    """A number stored as a 1-element array (or a numeric string), else None."""
    a = np.asarray(value)
    if a.size != 1:
        return None
    v = a.ravel()[0]
    if a.dtype.kind in "iuf":
        return float(v)
    if a.dtype.kind in "US":
        try:
            return float(v)
        except ValueError:
            return None
    return None


def _flatten_mat(data: dict) -> dict:
    """MATLAB variables, structs' fields as ``struct.field``."""
    flat = {}
    for name, value in data.items():
        if name.startswith("__"):
            continue
        if isinstance(value, np.ndarray) and value.dtype.names and value.size == 1:
            for field in value.dtype.names:
                flat[f"{name}.{field}"] = np.asarray(value[field].ravel()[0])
        else:
            flat[name] = value
    return flat


def _is_signal(value) -> bool:
    a = np.asarray(value)
    return (a.dtype.kind in "iuf" and a.size >= MIN_SAMPLES
            and sum(d > 1 for d in a.shape) == 1)


def _pick(path, flat: dict, variable):
    """The signal variable of a flat mapping: the named one, or the obvious one."""
    if variable is not None:
        if variable not in flat:
            raise InputError(f"{path}: no variable {variable!r} in the file: it holds "
                             f"{', '.join(sorted(flat)) or 'nothing'}")
        if not _is_signal(flat[variable]):
            raise InputError(f"{path}: variable {variable!r} (shape "
                             f"{np.shape(flat[variable])}) is not a signal: accepted a "
                             f"numeric vector of >= {MIN_SAMPLES} samples")
        return variable
    signals = sorted(k for k, v in flat.items() if _is_signal(v))
    if len(signals) == 1:
        return signals[0]
    for ending in ("_DE_time", ".gs"):  # CWRU drive end, MFPT
        found = [k for k in signals if k.endswith(ending)]
        if len(found) == 1:
            return found[0]
    for name in ("signal", "x", "data"):
        if name in signals:
            return name
    if not signals:
        raise InputError(f"{path}: no signal in the file (a numeric vector of >= "
                         f"{MIN_SAMPLES} samples): it holds {', '.join(sorted(flat))}")
    raise InputError(f"{path}: several signals in the file ({', '.join(signals)}): "
                     "name one with --variable")


def _metadata(flat: dict, variable: str):
    """Sampling rate [Hz] and shaft speed [Hz] stored next to a variable, if any."""
    scope = variable.rsplit(".", 1)[0] + "." if "." in variable else ""
    lower = {k.lower(): k for k in flat}

    def find(keys):
        for prefix in dict.fromkeys((scope, "")):
            for key in keys:
                if (prefix + key).lower() in lower:
                    name = lower[(prefix + key).lower()]
                    value = _scalar(flat[name])
                    if value is not None:
                        return value, name
        return None, None

    fs, _ = find(FS_KEYS)
    hz, hz_name = find(HZ_KEYS)
    if hz is not None:
        return fs, hz, f"{hz_name} = {hz:g} Hz in the file"
    rpm, rpm_name = find(RPM_KEYS)
    if rpm is None:  # CWRU: XNNNRPM beside XNNN_DE_time
        stem = variable.split("_", 1)[0]
        for name in sorted(flat, key=lambda k: not k.startswith(stem)):
            if name.endswith("RPM") and _scalar(flat[name]) is not None:
                rpm, rpm_name = _scalar(flat[name]), name
                break
    if rpm is not None:
        return fs, rpm / 60.0, f"{rpm_name} = {rpm:g} rpm in the file"
    return fs, None, ""


def _vector(path, value, variable) -> np.ndarray:
    x = np.asarray(value, dtype=float).ravel()
    bad = ~np.isfinite(x)
    if bad.any():
        nan = int(np.isnan(x).sum())
        counts = " and ".join(f"{k} {what}" for k, what in
                              ((nan, "NaN"), (int(bad.sum()) - nan, "infinite")) if k)
        raise InputError(f"{path}: {variable} holds {counts} samples of {x.size} (the first "
                         f"at sample {int(np.argmax(bad))}); accepted finite samples: fill "
                         "or cut out the gaps")
    return x


def _read_mapping(path, flat, variable, quantity="signal") -> Recording:
    name = _pick(path, flat, variable)
    fs, hz, source = _metadata(flat, name)
    return Recording(signal=_vector(path, flat[name], name), fs=fs, shaft_hz=hz,
                     speed_source=source, quantity=quantity, file=str(path), variable=name)


def _read_mat(path, variable) -> Recording:
    import scipy.io

    try:
        data = scipy.io.loadmat(path)
    except NotImplementedError as exc:  # MATLAB v7.3 files are HDF5
        raise InputError(f"{path}: cannot be read by scipy.io.loadmat ({exc})") from None
    except Exception as exc:
        raise InputError(f"{path}: cannot be read as a MATLAB file ({exc})") from None
    flat = _flatten_mat(data)
    known = any(k.endswith(("_DE_time", "_FE_time", "_BA_time", ".gs")) for k in flat)
    return _read_mapping(path, flat, variable, "acceleration" if known else "signal")


def _read_npz(path, variable) -> Recording:
    try:
        with np.load(path, allow_pickle=False) as data:
            flat = {k: data[k] for k in data.files}
    except Exception as exc:
        raise InputError(f"{path}: cannot be read as a .npz file ({exc})") from None
    quantity = str(flat.pop("quantity")) if "quantity" in flat else "signal"
    return _read_mapping(path, flat, variable, quantity)


def _read_npy(path, variable) -> Recording:
    try:
        x = np.load(path, allow_pickle=False)
    except Exception as exc:
        raise InputError(f"{path}: cannot be read as a .npy file ({exc})") from None
    if variable is not None:
        raise InputError(f"{path}: a .npy file holds one array; --variable {variable!r} "
                         "does not apply")
    return _read_mapping(path, {"array": x}, None)


def _read_csv(path, variable) -> Recording:
    try:
        with open(path, encoding="utf-8") as fh:
            first = fh.readline()
        tokens = [t.strip() for t in first.split(",")]
        header = any(_scalar(t) is None for t in tokens if t)
        table = np.genfromtxt(path, delimiter=",", skip_header=1 if header else 0,
                              dtype=float, ndmin=2)
    except Exception as exc:
        raise InputError(f"{path}: cannot be read as a .csv file ({exc})") from None
    names = tokens if header else [str(i) for i in range(table.shape[1])]
    if len(names) != table.shape[1]:
        raise InputError(f"{path}: {len(names)} header names for {table.shape[1]} columns")
    flat = {name: table[:, i] for i, name in enumerate(names)}
    fs = None
    time = next((n for n in names if n.lower() in ("t", "time", "time_s")), None)
    signal = _pick(path, {k: v for k, v in flat.items() if k != time}, variable)
    for name in filter(None, (time, signal)):  # genfromtxt reads text as NaN, silently
        if np.isnan(flat[name]).any():
            _refuse_text(path, names.index(name), name, skip=int(header))
    if time is not None:
        dt = np.diff(flat.pop(time))
        if dt.size and np.all(dt > 0) and np.ptp(dt) <= 1e-6 * dt.mean():
            fs = 1.0 / float(dt.mean())
    rec = _read_mapping(path, flat, variable)
    rec.fs = rec.fs if rec.fs is not None else fs
    return rec


def _refuse_text(path, column: int, name: str, skip: int) -> None:
    """An InputError naming the first cell of a CSV column that holds no number, if any
    (a NaN there is a sample, left to :func:`_vector`)."""
    with open(path, encoding="utf-8") as fh:
        for line_no, line in enumerate(fh, 1):
            line = line.split("#", 1)[0]  # as genfromtxt: comments and blank lines skipped
            if line_no <= skip or not line.strip():
                continue
            cells = line.split(",")
            cell = cells[column].strip() if column < len(cells) else ""
            if _scalar(cell) is None:
                raise InputError(f"{path}: line {line_no}, column {name!r} holds "
                                 f"{repr(cell) if cell else 'nothing'}, not a number; "
                                 "accepted a number in every row of a signal or time column")


def _measure_row(path, row: int, x: np.ndarray, reference: np.ndarray | None):
    """A dataset row's true IAS and reference [rad/s] as its unit's encoder measures them.

    The torch Dataset's measurement (:class:`datasets.torch_dataset.IASDataset` with
    ``measure=True``): :meth:`datasets.measurement.FileEncoder.measure` of the file's
    encoder with the row's unit, nominal speed and jitter seed (``records/encoder_seed``,
    ``records/reference_encoder_seed`` for the reference), from the file's record table.
    """
    from datasets.measurement import FileEncoder
    from datasets.splits import read_table

    try:
        encoder = FileEncoder.of_file(path)
        t = read_table([path], scan_samples=False)  # the row's samples read already
    except ValueError as exc:
        raise InputError(f"{path}: signals[{row}] cannot be read as its unit's encoder "
                         f"measures it ({exc})") from None

    def measured(ias, seed):
        return encoder.measure(ias, t.fs, t.unit[row], t.nominal_speed[row], seed[row])

    return (measured(x, t.encoder_seed),
            None if reference is None else measured(reference, t.reference_encoder_seed))


def _read_hdf5(path, variable, row, reference=False, measure=False) -> Recording:
    import h5py

    from datasets.file_check import DatasetFileError, check_open_file, open_dataset_file
    from sim.record import FORMAT

    try:  # an empty, truncated or foreign file named as such
        opened = open_dataset_file(path)
    except DatasetFileError as exc:
        raise InputError(str(exc)) from None
    try:
        with opened as f:
            kind = ("record" if f.attrs.get("format") == FORMAT else
                    "dataset" if "schema_version" in f.attrs else "plain")
            if kind == "dataset":  # whole, before a row is read; the row's samples below
                check_open_file(path, f, scan_samples=False)
            n_rows = f["signals"].shape[0] if kind == "dataset" else None
            reference = reference and kind == "dataset" and "references" in f
            plain = ({k: f[k][()] for k in f if isinstance(f[k], h5py.Dataset)}
                     if kind == "plain" else None)
            attrs = {k: f.attrs[k] for k in f.attrs} if kind == "plain" else None
    except DatasetFileError as exc:
        raise InputError(str(exc)) from None
    except Exception as exc:
        raise InputError(f"{path}: cannot be read as an HDF5 file ({exc})") from None
    if kind == "plain":
        rec = _read_mapping(path, {**plain, **attrs}, variable)
        return rec
    if kind == "dataset":
        from datasets.store import StoreError, load_arrays

        if row is None:
            if n_rows != 1:
                raise InputError(f"{path}: a dataset of {n_rows} records: choose one with "
                                 "--row")
            row = 0
        if not 0 <= row < n_rows:
            raise InputError(f"{path}: --row {row}: accepted 0..{n_rows - 1}")
        if variable not in (None, "signals"):
            raise InputError(f"{path}: a dataset file holds the carrier IAS only "
                             f"('signals'), not {variable!r}")
        try:
            data = load_arrays(path, rows=[row], references=reference)
        except StoreError as exc:  # it checks the file (datasets.file_check) and names it
            raise InputError(str(exc)) from None
        except OSError as exc:  # a chunk that cannot be read
            raise InputError(f"{path}: signals[{row}] cannot be read ({exc})") from None
        x = _vector(path, data["signals"][0], f"signals[{row}]")
        ref = _vector(path, data["references"][0], f"references[{row}]") if reference \
            else None
        if measure:
            x, ref = _measure_row(path, row, x, ref)
        rpm, torque = (float(v) for v in data["operating"][0])
        return Recording(signal=x, fs=float(data["fs"]), shaft_hz=None, speed_source="",
                         quantity="ias", file=str(path), variable=f"signals[{row}]",
                         case=data["base_case"], operating=(rpm, torque), reference=ref,
                         measured=bool(measure))
    from sim.record import read_record

    try:
        result = read_record(path)
    except Exception as exc:
        raise InputError(f"{path}: cannot be read as a simulation record ({exc})") from None
    channel = variable or ("carrier_ias" if "carrier_ias" in result.channels
                           else next(iter(result.channels)))
    if channel not in result.channels:
        raise InputError(f"{path}: no channel {channel!r} in the record: it holds "
                         f"{', '.join(result.channels)}")
    x = np.asarray(result.channels[channel], dtype=float)
    name = channel
    if x.ndim == 2:
        r = 0 if row is None else row
        if not 0 <= r < x.shape[0]:
            raise InputError(f"{path}: --row {r}: {channel} has rows 0..{x.shape[0] - 1} "
                             "(one per planet)")
        x, name = x[r], f"{channel}[{r}]"
    elif row is not None:
        raise InputError(f"{path}: {channel} has one row; --row does not apply")
    return Recording(signal=_vector(path, x, name), fs=float(result.fs), shaft_hz=None,
                     speed_source="", quantity="ias" if channel.endswith("_ias")
                     else "acceleration", file=str(path), variable=name, case=result.case)


def read_recording(path, variable=None, row=None, *, reference: bool = False,
                   measure: bool = False) -> Recording:
    """Read one signal and what the file says about it.

    Parameters
    ----------
    path : path-like
        ``.mat`` (scipy.io.loadmat; struct fields as ``struct.field``),
        ``.npy``, ``.npz``, ``.csv`` (an optional header row; a ``time``
        column gives the sampling rate), ``.h5``/``.hdf5`` (a record of
        :mod:`sim.record`, a :mod:`datasets` file, or plain datasets).
    variable : str, optional
        The variable, field, column or channel; by default the only signal,
        else the obvious one (a CWRU ``*_DE_time``, an MFPT ``bearing.gs``,
        ``signal``), else an error naming the choices.
    row : int, optional
        Record of a dataset file, or planet row of a per-planet channel.
    reference : bool
        Also read a dataset row's stored healthy reference (``Recording.reference``),
        where the file holds references (a file without them gives None).
    measure : bool
        Read a dataset row (and its reference) as its unit's encoder measures the stored
        true IAS, as the torch Dataset serves it with ``measure=True``
        (:mod:`datasets.measurement`; an error for a file made without an encoder). Any
        other recording is read as given: it is a measurement already.

    Raises
    ------
    InputError
        If the file does not exist, is empty or cannot be read (a dataset file is
        checked whole first, :func:`datasets.file_check.check_open_file`), holds no
        such signal, or the signal holds NaN or infinite samples (or, in a CSV, text).
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such file")
    if path.stat().st_size == 0:
        raise InputError(f"{path}: an empty file (0 bytes): never written, or its copy "
                         "failed; copy it again")
    suffix = path.suffix.lower()
    if row is not None and suffix not in (".h5", ".hdf5", ".hdf"):
        raise InputError(f"{path}: --row applies to HDF5 records and datasets only")
    readers = {".mat": _read_mat, ".npz": _read_npz, ".npy": _read_npy, ".csv": _read_csv}
    if suffix in readers:
        rec = readers[suffix](path, variable)
    elif suffix in (".h5", ".hdf5", ".hdf"):
        rec = _read_hdf5(path, variable, row, reference, measure)
    else:
        raise InputError(f"{path}: unknown file type {suffix!r}: accepted .mat, .npy, .npz, "
                         ".csv, .h5, .hdf5")
    if rec.signal.size < MIN_SAMPLES:
        raise InputError(f"{path}: {rec.variable} has {rec.signal.size} samples: accepted "
                         f">= {MIN_SAMPLES}")
    return rec

