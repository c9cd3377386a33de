"""The HDF5 store, written so that a crash never leaves a corrupt or partial file.

While a dataset is generated, each finished record is one small file in the
work directory ``<output>.parts/``, written to a temporary name and renamed
(an atomic step on POSIX), so a process killed at any instant leaves only
whole records there. When every record is done the HDF5 file is assembled
under a temporary name and renamed onto ``<output>``: readers see either no
file or a complete one. A rerun of the same config reads the work directory
and simulates only what is missing.

Layout of the HDF5 file (``SCHEMA_VERSION``; ``docs/DATASET.md`` is the card):

- ``signals`` float32 (n_records, n_samples): the clean, true carrier IAS minus
  the record's nominal carrier speed ``records/nominal_speed`` [rad/s] (float32
  would round the 1e-4 rad/s fluctuation of a 13 rad/s IAS to 1e-6; about the
  nominal speed it keeps it to 1e-11), chunked one record per chunk,
  LZF-compressed (ships with every h5py; no byte shuffle, which compressed the
  fluctuation no better and cut reads tenfold);
- ``references`` float32 (n, n_samples), with ``dataset.reference``: each record's
  healthy reference (its unit's healthy gearbox at its condition, with randomness
  of its own), minus the same nominal speed, stored as ``signals``;
- ``labels/``: ``kinds`` uint8 (n, 6) multi-hot, ``class_id`` int16 (n,),
  ``contributions`` float32 (n, 6) (energy shares), ``interaction`` float32 (n,),
  ``contributions_coherence`` float32 (n, 6) (the seed paper's coherence shares),
  ``planet`` int8 (n, 6), and severities ``order``, ``amplitude`` [m],
  ``position_deg``, ``width`` [m], ``depth`` [m] float32 (n, 6), NaN where a kind
  is absent or the field does not apply;
- ``operating/``: ``input_speed_rpm``, ``load_torque`` [N m] float64 (n,);
- ``records/``: ``index`` int64, ``seed`` uint64, ``unit`` int32 (-1: none),
  ``effects_seed``, ``reference_seed``, ``encoder_seed``,
  ``reference_encoder_seed`` uint64, ``nominal_speed`` float64 [rad/s] (the
  kinematic carrier speed), ``case`` (JSON of every parameter of the record's
  sim.Case, its unit's drawn values and its effects included), ``simulations``
  int16, ``seconds``;
- ``failed/``: ``index`` and ``reason`` of records that failed every try;
- root attributes: ``schema_version``, ``package_version``, ``git_commit``,
  ``created``, ``fs``, ``n_samples``, ``n_records``, ``fault_kinds``,
  ``class_table`` (JSON), ``config`` (resolved YAML), ``fingerprint``,
  ``unit_family``.

Schema-1.1 files are still read (:func:`load_arrays`, :func:`datasets.splits.read_table`)
with the fields they have; :func:`stored_records` (``dataset.reuse``) refuses them.
"""

from __future__ import annotations

import errno
import json
import os
import shutil
import subprocess
import sys
from datetime import datetime, timezone
from pathlib import Path

import h5py
import numpy as np

from sim import FAULT_KINDS

from .file_check import check_dataset_file, read_rows
from .file_layout import (
    LABEL_DTYPES,
    READABLE_VERSIONS,  # noqa: F401 - offered here, where the docs name it
    RECORD_COLUMNS,
    SCALAR_LABELS,
    SCHEMA2_DEFAULTS,
    SCHEMA2_VERSIONS,
    SCHEMA_VERSION,
    StoreError,
    schema1_fields,
    schema_version,
)
from .labels import class_table


def _atomic_write_bytes(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:  # a full disk, a kill: no partial file left behind
        tmp.unlink(missing_ok=True)
        raise


OUT_OF_SPACE = (errno.ENOSPC, errno.EDQUOT, errno.EFBIG)
"""Errors of a file system that refuses to grow a file: full, over quota, over the
process's file-size limit."""


def out_of_space(err: BaseException) -> bool:
    """Whether ``err`` says the file system would not take more bytes.

    h5py reports HDF5's write failures as an OSError without errno, the C library's
    errno and message in its text, so the text is read too.
    """
    if isinstance(err, OSError) and err.errno in OUT_OF_SPACE:
        return True
    text = str(err)
    return any(f"errno = {code}," in text or os.strerror(code) in text
               for code in OUT_OF_SPACE)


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
        """Store one finished record atomically.

        ``result`` is what :func:`datasets.worker.simulate_record` returns. A writer of
        other records (a synthetic file) may leave out what schema 2 added: ``unit``
        is then -1 (no unit), the seeds 0, ``labels["interaction"]`` and
        ``labels["contributions_coherence"]`` NaN (not computed), and no reference.
        """
        import io

        buf = io.BytesIO()
        result = {**SCHEMA2_DEFAULTS, **result}
        labels = {"interaction": np.float32(np.nan),
                  "contributions_coherence": np.full(len(FAULT_KINDS), np.nan, np.float32),
                  **result["labels"]}
        meta = {"operating": result["operating"], "case": result["case"],
                "class_id": int(labels["class_id"]),
                **{k: result[k] for k in RECORD_COLUMNS}}
        arrays = {f"label_{k}": np.asarray(v) for k, v in labels.items()
                  if k != "class_id"}
        if result.get("reference") is not None:
            arrays["reference"] = result["reference"]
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
            reference = z["reference"] if "reference" in z.files else None
            return {"signal": z["signal"], "reference": reference, "labels": labels, **meta}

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
             fingerprint: str, unit_family: str = "", references: bool | None = None
             ) -> Path:
    """Write the HDF5 file from the finished records, atomically.

    Parameters
    ----------
    parts : PartStore
        Where the finished records are.
    indices : sequence of int
        The records to store, in order (the finished ones).
    fs : float
        Sampling rate [Hz].
    unit_family : str
        The root attribute ``unit_family`` (:func:`datasets.units.unit_family`).
    references : bool, optional
        Whether to write ``references`` (every record must then have one); None:
        if the first record has one.
    """
    indices = sorted(indices)
    out = parts.output
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")
    try:
        _in_child(_write_file, tmp, parts, indices, references=references, fs=fs,
                  config_yaml=config_yaml, fingerprint=fingerprint, unit_family=unit_family)
        os.replace(tmp, out)
    except BaseException:  # a full disk, a kill: no half-written file left behind
        tmp.unlink(missing_ok=True)
        raise
    return out


def _in_child(function, *args, **kwargs) -> None:
    """Run ``function`` in a child process; raise what it raised, as this process would.

    The HDF5 library cannot always close a file whose write failed (a full disk): it
    may crash the process freeing it. The child reports its outcome through a pipe and
    leaves at once, so that the generator survives to say what happened.
    """
    import multiprocessing

    context = multiprocessing.get_context(
        "fork" if sys.platform.startswith("linux") else "spawn")
    receive, send = context.Pipe(duplex=False)
    child = context.Process(target=_child_main, args=(send, function, args, kwargs))
    child.start()
    send.close()
    try:
        outcome = receive.recv()
    except EOFError:  # it died before it could say why
        outcome = None
    finally:
        child.join()
        receive.close()
    if outcome is None:
        outcome = ("died", None, None, f"the writing process died, exit code {child.exitcode}")
    kind, name, code, text = outcome
    if kind == "ok":
        return
    if name == "StoreError":
        raise StoreError(text)
    if name == "KeyboardInterrupt":
        raise KeyboardInterrupt
    # h5py reports some failed writes (a flush) as a RuntimeError: one whose text says
    # the file system refused more bytes is that OSError.
    if code is not None or name == "OSError" or out_of_space(RuntimeError(text)):
        raise OSError(code, text) if code is not None else OSError(text)
    raise RuntimeError(f"writing the file failed ({name or kind}): {text}")


def _child_main(send, function, args, kwargs) -> None:
    try:
        function(*args, **kwargs)
        send.send(("ok", None, None, ""))
    except BaseException as err:  # noqa: BLE001 - everything goes back to the parent
        send.send(("error", type(err).__name__, getattr(err, "errno", None), str(err)))
    finally:
        send.close()
        os._exit(0)


def _write_file(tmp, parts, indices, *, references, fs, config_yaml, fingerprint,
                unit_family) -> None:
    first = parts.read(indices[0]) if indices else None
    n = len(indices)
    n_samples = first["signal"].shape[-1] if first else 0
    if references is None:
        references = first is not None and first["reference"] is not None
    with h5py.File(tmp, "w") as f:
        f.attrs.update({
            "schema_version": SCHEMA_VERSION, "package_version": _package_version(),
            "git_commit": _git_commit(),
            "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "fs": float(fs), "n_samples": int(n_samples), "n_records": n,
            "fault_kinds": json.dumps(list(FAULT_KINDS)),
            "class_table": json.dumps(dict(class_table())),
            "config": config_yaml, "fingerprint": fingerprint,
            "unit_family": unit_family})

        def record_signals(name, description):
            ds = f.create_dataset(name, (n, n_samples), dtype=np.float32,
                                  chunks=(1, max(n_samples, 1)) if n else None,
                                  compression="lzf" if n else None)
            ds.attrs["units"] = "rad/s"
            ds.attrs["description"] = description
            return ds

        signals = record_signals("signals", "clean carrier IAS minus records/nominal_speed: "
                                 "add that back (in float64) for the IAS")
        refs = record_signals("references", "the record's healthy reference: its unit's "
                              "healthy gearbox at its condition, with randomness of its "
                              "own; clean carrier IAS minus records/nominal_speed") \
            if references else None
        # Signals go one row at a time (they may not fit in memory); the small
        # per-record columns are collected and written once each.
        columns = {f"labels/{k}": [] for k in LABEL_DTYPES}
        columns.update({k: [] for k in ("operating/input_speed_rpm", "operating/load_torque",
                                        "records/case")})
        columns.update({f"records/{k}": [] for k in RECORD_COLUMNS})
        for row, i in enumerate(indices):
            r = parts.read(i)
            signals[row] = r["signal"]
            if refs is not None:
                if r["reference"] is None:
                    raise StoreError(f"record {i} has no healthy reference: accepted every "
                                     "record with one, or none")
                refs[row] = r["reference"]
            for k in LABEL_DTYPES:
                columns[f"labels/{k}"].append(r["labels"][k])
            rpm, torque = r["operating"]
            columns["operating/input_speed_rpm"].append(rpm)
            columns["operating/load_torque"].append(torque)
            columns["records/case"].append(json.dumps(r["case"], sort_keys=True))
            for k in RECORD_COLUMNS:
                columns[f"records/{k}"].append(r[k])
        dtypes = {**{f"labels/{k}": dt for k, dt in LABEL_DTYPES.items()},
                  "operating/input_speed_rpm": np.float64, "operating/load_torque": np.float64,
                  **{f"records/{k}": dt for k, dt in RECORD_COLUMNS.items()}}
        shapes = {f"labels/{k}": (n,) if k in SCALAR_LABELS else (n, 6) for k in LABEL_DTYPES}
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


def stored_records(path, indices):
    """The records ``indices`` of a finished dataset file, as :meth:`PartStore.write` takes.

    Raises
    ------
    StoreError
        For a file of another schema version than :data:`SCHEMA_VERSION` (its records
        lack what this version stores).
    """
    with h5py.File(path, "r") as f:
        version = schema_version(path, f)
        if version not in SCHEMA2_VERSIONS:
            raise StoreError(f"{path} is a schema-{version} file: its records lack what "
                             f"schema {SCHEMA_VERSION} stores (units, references, the "
                             "energy-share label); regenerate it")
        row_of = {int(i): row for row, i in enumerate(f["records/index"][:])}
        labels = {k: f[f"labels/{k}"] for k in LABEL_DTYPES}
        refs = f["references"] if "references" in f else None
        for i in indices:
            row = row_of[int(i)]
            yield {"index": int(i), "signal": f["signals"][row],
                   "reference": refs[row] if refs is not None else None,
                   "operating": [float(f["operating/input_speed_rpm"][row]),
                                 float(f["operating/load_torque"][row])],
                   "case": json.loads(f["records/case"][row]),
                   **{k: f[f"records/{k}"][row].item() for k in RECORD_COLUMNS},
                   "labels": {k: v[row] for k, v in labels.items()}}


def load_arrays(path, rows=None, *, references: bool = False) -> dict:
    """Signals and labels of a dataset file as numpy arrays (for diagnosers and metrics).

    Parameters
    ----------
    path : path-like
        A file written by :func:`assemble` (schema 2.0, or 1.1 read with the fields it
        has: see :func:`schema1_fields`).
    rows : array_like of int, optional
        Which records (rows), in that order (repeats allowed); all if None. Only these
        rows' samples are read (each distinct row once, consecutive rows as one slice).
    references : bool
        Also return the healthy references (``references``); an error for a file
        without them.

    Returns
    -------
    dict
        ``signals`` float64 (n, n_samples), the true IAS [rad/s], ``fs`` [Hz], ``kinds``,
        ``class_id``, ``contributions`` (the primary label: the energy shares; a
        schema-1.1 file's coherence shares), ``contributions_coherence``,
        ``interaction``, ``operating`` (n, 2) [rpm, N m], ``index`` (record indices),
        ``unit`` (-1: the nominal gearbox), ``schema_version``, ``base_case`` (the
        sim.Case of the first record without its faults and operating point, for
        kinematics) and, if asked, ``references`` float64 (n, n_samples) [rad/s].

    Raises
    ------
    datasets.file_check.DatasetFileError
        A StoreError naming the file and what is wrong, before anything is returned: not
        a dataset file, cut short, a field missing or of the wrong shape or dtype, an
        unreadable schema version, or ``references`` asked of a file without them (all
        before any sample is read); a row asked for whose samples (or its reference's,
        asked for or not) are not finite or cannot be read.
    IndexError
        For a row outside the file.
    """
    import sim

    check_dataset_file(path, references=references, scan_samples=False)
    with h5py.File(path, "r") as f:
        version = schema_version(path, f)
        n = f["signals"].shape[0]
        rows = np.arange(n) if rows is None else np.asarray(rows, dtype=np.int64)
        if rows.size and (rows.min() < 0 or rows.max() >= n):
            raise IndexError(f"rows outside 0..{n - 1} of {path}")
        if references and "references" not in f:
            raise StoreError(f"{path} holds no references (made with dataset.reference="
                             "false, or before schema 2): accepted references=False")
        distinct, inverse = np.unique(rows, return_inverse=True)  # h5py reads increasing
        samples = {name: read_rows(path, f, name, distinct,
                                   keep=name == "signals" or references)
                   for name in ("signals", "references") if name in f}
        in_order = np.array_equal(distinct, rows)  # increasing already: no reordering copy

        def ordered(name):
            return samples[name] if in_order else samples[name][inverse]

        def take(name):  # a per-record column: small, read whole
            return f[name][:][rows]

        nominal = take("records/nominal_speed")
        out = {"signals": ordered("signals") + nominal[:, None],
               "fs": float(f.attrs["fs"]),
               "kinds": take("labels/kinds"), "class_id": take("labels/class_id"),
               "contributions": take("labels/contributions"),
               "operating": np.column_stack([take("operating/input_speed_rpm"),
                                             take("operating/load_torque")]),
               "index": take("records/index"), "schema_version": version}
        if version in SCHEMA2_VERSIONS:
            out.update(contributions_coherence=take("labels/contributions_coherence"),
                       interaction=take("labels/interaction"), unit=take("records/unit"))
        else:
            out.update(contributions_coherence=out["contributions"].copy(),
                       **schema1_fields(rows.size))
        if references:
            out["references"] = ordered("references") + nominal[:, None]
        first = json.loads(f["records/case"][0]) if n else None
    if first is not None:
        first.update(faults=[], name="base")
        out["base_case"] = sim.Case.from_dict(first)
    return out
