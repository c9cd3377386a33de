"""The HDF5 store, written so that a crash never leaves a corrupt or partial file.

While a dataset is generated, each finished record is one small file in the
work directory ``<output>.parts/``, written to a temporary name and renamed
(an atomic step on POSIX), so a process killed at any instant leaves only
whole records there. When every record is done the HDF5 file is assembled
under a temporary name and renamed onto ``<output>``: readers see either no
file or a complete one. A rerun of the same config reads the work directory
and simulates only what is missing.

Layout of the HDF5 file (``SCHEMA_VERSION``; ``docs/DATASET.md`` is the card):

- ``signals`` float32 (n_records, n_samples): the clean carrier IAS minus
  the record's nominal carrier speed ``records/nominal_speed`` [rad/s] (float32
  would round the 1e-4 rad/s fluctuation of a 13 rad/s IAS to 1e-6; about the
  nominal speed it keeps it to 1e-11), chunked one record per chunk,
  LZF-compressed (ships with every h5py; no byte shuffle, which compressed the
  fluctuation no better and cut reads tenfold);
- ``labels/``: ``kinds`` uint8 (n, 6) multi-hot, ``class_id`` int16 (n,),
  ``contributions`` float32 (n, 6), ``planet`` int8 (n, 6), and severities
  ``order``, ``amplitude`` [m], ``position_deg``, ``width`` [m], ``depth`` [m]
  float32 (n, 6), NaN where a kind is absent or the field does not apply;
- ``operating/``: ``input_speed_rpm``, ``load_torque`` [N m] float64 (n,);
- ``records/``: ``index`` int64, ``seed`` uint64, ``nominal_speed`` float64
  [rad/s] (the kinematic carrier speed), ``case`` (JSON of every
  parameter of the record's sim.Case), ``simulations`` int16, ``seconds``;
- ``failed/``: ``index`` and ``reason`` of records that failed every try;
- root attributes: ``schema_version``, ``package_version``, ``git_commit``,
  ``created``, ``fs``, ``n_samples``, ``n_records``, ``fault_kinds``,
  ``class_table`` (JSON),
  ``config`` (resolved YAML), ``fingerprint``.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from datetime import datetime, timezone
from pathlib import Path

import h5py
import numpy as np

from sim import FAULT_KINDS

from .labels import SEVERITY_FIELDS, class_table

SCHEMA_VERSION = "1.1"
LABEL_DTYPES = {"kinds": np.uint8, "class_id": np.int16, "contributions": np.float32,
                "planet": np.int8, **{name: np.float32 for name in SEVERITY_FIELDS}}


class StoreError(RuntimeError):
    """The output cannot be written as asked (for instance, another config made it)."""


def _atomic_write_bytes(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


class PartStore:
    """The work directory of one output: finished records, failures, the config."""

    def __init__(self, output: str | os.PathLike):
        self.output = Path(output)
        self.dir = self.output.with_name(self.output.name + ".parts")

    def open(self, fingerprint: str, config_yaml: str, overwrite: bool) -> None:
        """Create the work directory, or check that it belongs to this config.

        Raises
        ------
        StoreError
            If ``<output>`` or its work directory was made by another config
            and ``overwrite`` is false.
        """
        stamp = self.dir / "fingerprint"
        existing = None
        if self.output.exists():
            try:
                with h5py.File(self.output, "r") as f:
                    existing = f.attrs.get("fingerprint")
            except OSError:
                existing = "unreadable"
        elif stamp.exists():
            existing = stamp.read_text().strip()
        if existing is not None and existing != fingerprint:
            if not overwrite:
                raise StoreError(
                    f"{self.output} was made with another config (fingerprint {existing}, "
                    f"this one {fingerprint}): set dataset.overwrite=true to replace it, or "
                    "write elsewhere with dataset.output=...")
            self.output.unlink(missing_ok=True)
            shutil.rmtree(self.dir, ignore_errors=True)
        self.dir.mkdir(parents=True, exist_ok=True)
        (self.dir / "failed").mkdir(exist_ok=True)
        if not stamp.exists():
            _atomic_write_bytes(self.dir / "config.yaml", config_yaml.encode())
            _atomic_write_bytes(stamp, fingerprint.encode())

    def _path(self, index: int) -> Path:
        return self.dir / f"{index:08d}.npz"

    def done(self) -> set[int]:
        """Indices of the records already finished."""
        if not self.dir.exists():
            return set()
        return {int(p.stem) for p in self.dir.glob("*.npz") if p.stem.isdigit()}

    def write(self, result: dict) -> None:
        """Store one finished record atomically."""
        import io

        buf = io.BytesIO()
        meta = {"index": result["index"], "operating": result["operating"],
                "nominal_speed": result["nominal_speed"],
                "case": result["case"], "seed": result["seed"],
                "simulations": result["simulations"], "seconds": result["seconds"],
                "class_id": int(result["labels"]["class_id"])}
        arrays = {f"label_{k}": np.asarray(v) for k, v in result["labels"].items()
                  if k != "class_id"}
        np.savez(buf, signal=result["signal"], meta=np.array(json.dumps(meta)), **arrays)
        _atomic_write_bytes(self._path(result["index"]), buf.getvalue())
        (self.dir / "failed" / f"{result['index']:08d}.json").unlink(missing_ok=True)

    def write_failure(self, index: int, reason: str) -> None:
        _atomic_write_bytes(self.dir / "failed" / f"{index:08d}.json",
                            json.dumps({"index": index, "reason": reason}).encode())

    def failures(self) -> dict[int, str]:
        out = {}
        for p in sorted((self.dir / "failed").glob("*.json")):
            item = json.loads(p.read_text())
            out[int(item["index"])] = item["reason"]
        return out

    def read(self, index: int) -> dict:
        with np.load(self._path(index)) as z:
            meta = json.loads(str(z["meta"]))
            labels = {k[len("label_"):]: z[k] for k in z.files if k.startswith("label_")}
            labels["class_id"] = meta["class_id"]
            return {"signal": z["signal"], "labels": labels, **meta}

    def remove(self) -> None:
        shutil.rmtree(self.dir, ignore_errors=True)


def _git_commit() -> str:
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=Path(__file__).parent,
                             capture_output=True, text=True, timeout=5)
        return out.stdout.strip() if out.returncode == 0 else "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def _package_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("planet-bearing-ias")
    except PackageNotFoundError:
        return "unknown"


def assemble(parts: PartStore, indices, *, fs: float, config_yaml: str,
             fingerprint: str) -> Path:
    """Write the HDF5 file from the finished records, atomically.

    Parameters
    ----------
    parts : PartStore
        Where the finished records are.
    indices : sequence of int
        The records to store, in order (the finished ones).
    fs : float
        Sampling rate [Hz].
    """
    indices = sorted(indices)
    out = parts.output
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")
    first = parts.read(indices[0]) if indices else None
    n = len(indices)
    n_samples = first["signal"].shape[-1] if first else 0
    with h5py.File(tmp, "w") as f:
        f.attrs.update({
            "schema_version": SCHEMA_VERSION, "package_version": _package_version(),
            "git_commit": _git_commit(),
            "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "fs": float(fs), "n_samples": int(n_samples), "n_records": n,
            "fault_kinds": json.dumps(list(FAULT_KINDS)),
            "class_table": json.dumps(dict(class_table())),
            "config": config_yaml, "fingerprint": fingerprint})
        signals = f.create_dataset("signals", (n, n_samples), dtype=np.float32,
                                   chunks=(1, max(n_samples, 1)) if n else None,
                                   compression="lzf" if n else None)
        signals.attrs["units"] = "rad/s"
        signals.attrs["description"] = ("clean carrier IAS minus records/nominal_speed: add "
                                        "that back (in float64) for the IAS")
        # Signals go one row at a time (they may not fit in memory); the small
        # per-record columns are collected and written once each.
        columns = {f"labels/{k}": [] for k in LABEL_DTYPES}
        columns.update({k: [] for k in ("operating/input_speed_rpm", "operating/load_torque",
                                        "records/index", "records/seed",
                                        "records/nominal_speed", "records/case",
                                        "records/simulations", "records/seconds")})
        for row, i in enumerate(indices):
            r = parts.read(i)
            signals[row] = r["signal"]
            for k in LABEL_DTYPES:
                columns[f"labels/{k}"].append(r["labels"][k])
            rpm, torque = r["operating"]
            for key, value in (("operating/input_speed_rpm", rpm),
                               ("operating/load_torque", torque),
                               ("records/index", r["index"]), ("records/seed", r["seed"]),
                               ("records/nominal_speed", r["nominal_speed"]),
                               ("records/case", json.dumps(r["case"], sort_keys=True)),
                               ("records/simulations", r["simulations"]),
                               ("records/seconds", r["seconds"])):
                columns[key].append(value)
        dtypes = {**{f"labels/{k}": dt for k, dt in LABEL_DTYPES.items()},
                  "operating/input_speed_rpm": np.float64, "operating/load_torque": np.float64,
                  "records/index": np.int64, "records/seed": np.uint64,
                  "records/nominal_speed": np.float64, "records/simulations": np.int16,
                  "records/seconds": np.float32}
        shapes = {f"labels/{k}": (n,) if k == "class_id" else (n, 6) for k in LABEL_DTYPES}
        for key, values in columns.items():
            if key == "records/case":
                f.create_dataset(key, data=values if n else [], dtype=h5py.string_dtype())
            else:
                data = np.asarray(values, dtype=dtypes[key]).reshape(shapes.get(key, (n,)))
                f.create_dataset(key, data=data)
        f["records/nominal_speed"].attrs["units"] = "rad/s"
        failed = parts.failures()
        f.create_dataset("failed/index", data=np.array(sorted(failed), dtype=np.int64))
        f.create_dataset("failed/reason", data=[failed[i] for i in sorted(failed)],
                         dtype=h5py.string_dtype())
    os.replace(tmp, out)
    return out


def stored_records(path, indices):
    """The records ``indices`` of a finished dataset file, as :meth:`PartStore.write` takes."""
    with h5py.File(path, "r") as f:
        row_of = {int(i): row for row, i in enumerate(f["records/index"][:])}
        labels = {k: f[f"labels/{k}"] for k in LABEL_DTYPES}
        for i in indices:
            row = row_of[int(i)]
            yield {"index": int(i), "signal": f["signals"][row],
                   "operating": [float(f["operating/input_speed_rpm"][row]),
                                 float(f["operating/load_torque"][row])],
                   "nominal_speed": float(f["records/nominal_speed"][row]),
                   "case": json.loads(f["records/case"][row]),
                   "seed": int(f["records/seed"][row]),
                   "simulations": int(f["records/simulations"][row]),
                   "seconds": float(f["records/seconds"][row]),
                   "labels": {k: v[row] for k, v in labels.items()}}


def load_arrays(path, rows=None) -> dict:
    """Signals and labels of a dataset file as numpy arrays (for diagnosers and metrics).

    Parameters
    ----------
    path : path-like
        A file written by :func:`assemble`.
    rows : array_like of int, optional
        Which records (rows), in that order; all if None.

    Returns
    -------
    dict
        ``signals`` float64 (n, n_samples), the IAS [rad/s], ``fs`` [Hz], ``kinds``,
        ``class_id``, ``contributions``, ``operating`` (n, 2) [rpm, N m],
        ``index`` (record indices) and ``base_case`` (the sim.Case of the first
        record without its faults and operating point, for kinematics).
    """
    import sim

    with h5py.File(path, "r") as f:
        version = f.attrs.get("schema_version")
        if version != SCHEMA_VERSION:
            raise StoreError(f"{path}: schema version {version!r}, expected {SCHEMA_VERSION!r}")
        n = f["signals"].shape[0]
        rows = np.arange(n) if rows is None else np.asarray(rows, dtype=np.int64)
        if rows.size and (rows.min() < 0 or rows.max() >= n):
            raise IndexError(f"rows outside 0..{n - 1} of {path}")
        order = np.argsort(rows)
        sorted_rows = rows[order]
        inverse = np.empty_like(order)
        inverse[order] = np.arange(order.size)

        def take(name):
            return f[name][sorted_rows][inverse] if rows.size else f[name][:0]

        nominal = take("records/nominal_speed")
        out = {"signals": take("signals") + nominal[:, None], "fs": float(f.attrs["fs"]),
               "kinds": take("labels/kinds"), "class_id": take("labels/class_id"),
               "contributions": take("labels/contributions"),
               "operating": np.column_stack([take("operating/input_speed_rpm"),
                                             take("operating/load_torque")]),
               "index": take("records/index")}
        first = json.loads(f["records/case"][0]) if n else None
    if first is not None:
        first.update(faults=[], name="base")
        out["base_case"] = sim.Case.from_dict(first)
    return out
