"""HDF5 record of one simulation, readable with plain h5py.

Layout of a record (every quantity SI; frequencies in Hz)::

    /                      attributes: format, format_version, name, fs [Hz],
                           n_samples, duration [s], settle_time [s], step [s],
                           channels (names, in order), case_yaml (the full
                           Case.to_dict as YAML), sim_version, created (UTC,
                           ISO 8601)
    /<channel>             one float64 dataset per channel, named by channel
                           (carrier_ias, sun_ias [rad/s]: shape (n_samples,);
                           bearing_accel, outer_race_accel [m/s^2]: shape
                           (n_planets, n_samples)); attribute units
    /static_state          the static equilibrium the integration started from
    /params/gearbox        attributes: every field of sim.Gearbox
    /params/bearing        ... of sim.Bearing
    /params/operating      ... of sim.Operating
    /params/signal         ... of sim.Signal (channels as a list of strings)
    /params/faults         attribute n_faults; one subgroup per fault,
    /params/faults/<i>     i = 0, 1, ..., in Case.faults order: its fields
    /frequencies           attributes: sim.characteristic_frequencies [Hz]

For example, with h5py only::

    with h5py.File("case.h5") as f:
        ias = f["carrier_ias"][()]
        fs = f.attrs["fs"]
        depth = f["params/faults/0"].attrs["depth"]

The file is written to a temporary name in the same directory and renamed
over the target when complete, so a crash never leaves a partial record.
"""

from __future__ import annotations

import os
import uuid
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from .case import Case
from .integrate import SimulationResult
from .kinematics import characteristic_frequencies

FORMAT = "planet-bearing-ias/sim-record"
FORMAT_VERSION = 1
UNITS = {"carrier_ias": "rad/s", "sun_ias": "rad/s", "bearing_accel": "m/s^2",
         "outer_race_accel": "m/s^2"}
"""Units of each channel."""


def _plain(value):
    """Tuples to lists, recursively (YAML and HDF5 attributes take lists)."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def case_to_yaml(case: Case) -> str:
    """The full parameter set of a case as YAML text (:meth:`sim.Case.to_dict`)."""
    import yaml

    return yaml.safe_dump(_plain(case.to_dict()), sort_keys=False)


def case_from_yaml(text: str) -> Case:
    """Rebuild (and validate) a case from :func:`case_to_yaml`'s text."""
    import yaml

    return Case.from_dict(yaml.safe_load(text))


def _version() -> str:
    try:
        from importlib.metadata import version

        return version("planet-bearing-ias")
    except Exception:  # not installed: running from a source tree
        return "unknown"


def _set_attrs(group, values: dict) -> None:
    for key, value in values.items():
        group.attrs[key] = _plain(value)


def _write(f, result: SimulationResult) -> None:
    case = result.case
    params = case.to_dict()
    n_samples = int(next(iter(result.channels.values())).shape[-1])
    f.attrs["format"] = FORMAT
    f.attrs["format_version"] = FORMAT_VERSION
    f.attrs["name"] = case.name
    f.attrs["fs"] = float(result.fs)
    f.attrs["n_samples"] = n_samples
    f.attrs["duration"] = n_samples / float(result.fs)
    f.attrs["settle_time"] = float(case.signal.settle_time)
    f.attrs["step"] = float(result.step)
    f.attrs["channels"] = list(result.channels)
    f.attrs["case_yaml"] = case_to_yaml(case)
    f.attrs["sim_version"] = _version()
    f.attrs["created"] = datetime.now(timezone.utc).isoformat(timespec="seconds")
    for name, data in result.channels.items():
        ds = f.create_dataset(name, data=np.asarray(data, dtype=np.float64))
        ds.attrs["units"] = UNITS.get(name, "")
        ds.attrs["dims"] = "sample" if ds.ndim == 1 else "planet, sample"
    f.create_dataset("static_state", data=np.asarray(result.static_state, dtype=np.float64))
    group = f.create_group("params", track_order=True)
    for section in ("gearbox", "bearing", "operating", "signal"):
        _set_attrs(group.create_group(section, track_order=True), params[section])
    faults = group.create_group("faults", track_order=True)
    faults.attrs["n_faults"] = len(case.faults)
    for i, fault in enumerate(params["faults"]):
        _set_attrs(faults.create_group(str(i), track_order=True), fault)
    freqs = characteristic_frequencies(case.gearbox, case.bearing, case.operating)
    _set_attrs(f.create_group("frequencies", track_order=True), freqs.as_dict())


def write_record(path, result: SimulationResult) -> Path:
    """Write a simulation's record to an HDF5 file, atomically.

    Parameters
    ----------
    path : str or path-like
        Target file (conventionally ``<name>.h5``); replaced if it exists.
    result : SimulationResult
        What :func:`sim.simulate` returned.

    Returns
    -------
    Path
        The path written.
    """
    import h5py

    path = Path(path)
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex[:12]}.tmp")
    try:
        with h5py.File(tmp, "w", track_order=True) as f:
            _write(f, result)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def read_record(path) -> SimulationResult:
    """Read a record written by :func:`write_record`.

    Parameters
    ----------
    path : str or path-like
        The HDF5 file.

    Returns
    -------
    SimulationResult
        ``channels`` (dict of float64 arrays), ``fs`` [Hz], ``case``
        (rebuilt and validated by :meth:`sim.Case.from_dict` from the stored
        YAML), ``step`` [s] and ``static_state``.

    Raises
    ------
    ValueError
        If the file is not a record of this format.
    """
    import h5py

    with h5py.File(path, "r") as f:
        if f.attrs.get("format") != FORMAT:
            raise ValueError(f"{path}: not a simulation record (format attribute "
                             f"{f.attrs.get('format')!r}: accepted {FORMAT!r})")
        version = int(f.attrs["format_version"])
        if version > FORMAT_VERSION:
            raise ValueError(f"{path}: format_version {version}: accepted <= {FORMAT_VERSION}")
        channels = {str(name): f[str(name)][()] for name in f.attrs["channels"]}
        case = case_from_yaml(f.attrs["case_yaml"])
        return SimulationResult(case=case, fs=float(f.attrs["fs"]), channels=channels,
                                step=float(f.attrs["step"]),
                                static_state=f["static_state"][()])
