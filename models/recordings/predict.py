"""Diagnose one recording with a trained classifier: ``python -m models.predict FILE
--checkpoint CKPT`` or :func:`predict_file`.

The recording is read as :mod:`models.recordings.diagnose` reads it
(:func:`models.recordings.read.read_recording`, the same options:
:func:`models.recordings.diagnose.add_recording_arguments`). The checkpoint says which
classifier it is, and so what the recording must be:

- a **rig classifier** (:class:`models.rig.classifier.RigClassifier`, an ``.npz`` from
  ``RigClassifier.save``): an accelerometer channel of a bearing whose inner race turns
  at the shaft speed, with its sampling rate (``--fs`` or the file's), the shaft speed
  (``--shaft-hz``, ``--shaft-rpm`` or the file's) and the bearing (``--bearing NAME`` or
  ``--balls``, ``--ball-d``, ``--pitch-d``, ``--contact-deg``), all within what the
  checkpoint was trained for. The recording is cut into the checkpoint's windows, each
  classified; the report gives the share of windows of each class of
  :data:`models.rig.classifier.CLASSES` and the verdict, the majority class.
- a **planet-bearing IAS CNN** (a ``train.py`` or ``CNNDiagnoser.save`` checkpoint,
  :class:`models.learned.cnn_diagnoser.CNNDiagnoser`): the carrier IAS [rad/s] at the
  checkpoint's sampling rate and, as its ``meta["preprocess"]`` says, the operating
  condition (``--input-rpm`` [rpm], ``--load-torque`` [N m]: a ``load_torque`` scalar
  needs the torque, a simulated healthy reference both, one of its conditions) or the
  unit's own healthy IAS at that condition (``--reference FILE``: a stored healthy
  reference; ``--reference FILE FILE ...``, as many healthy runs of the unit at that
  condition as a network trained with ``data.reference_runs`` averages). A row of a
  dataset file (``FILE --row N``, a :mod:`datasets` file) holds
  its operating condition and, where the file was made with references, its unit's
  healthy reference (and, for a network that averages several, those of the next records
  of its unit at its condition, as it was trained): they are read from the file, and a
  flag given overrides the file's
  value (the report says so in one line, ``overridden``). What is missing is refused
  in one line naming everything the checkpoint reads. A dataset row holds the true IAS:
  for a network trained on the IAS as the unit's encoder measures it (``train.py
  data.measured=true``: ``measured`` of :func:`read_checkpoint`) the row and its
  reference are read through that measurement, as the torch Dataset serves them with
  ``measure=True`` (``read_recording(..., measure=True)``); for one trained on the true
  IAS, as stored. The report says which (``ias``). A recording of one's own is read as
  given: it is a measurement already. The recording is cut into
  consecutive windows (:func:`window_samples`),
  each diagnosed as one record; the report gives, per fault kind of
  :data:`sim.FAULT_KINDS`, the share of windows in which it is present (its score above
  the checkpoint's threshold), the mean presence probability, the verdict (present
  where the share is at least one half) and the compound type of those verdicts.

Every input the checkpoint does not read, or reads otherwise, is refused before any
work with an :class:`models.errors.InputError` naming the option or field and what
is accepted. Exit status: 0 on success, 2 on bad input (one line on stderr).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import zipfile
from pathlib import Path

import numpy as np

from sim import FAULT_KINDS

from ..errors import InputError
from .diagnose import add_recording_arguments, report_or_refuse
from .read import Recording, read_recording
from .setup import setup

__all__ = ["KINDS", "ORDER_MARGIN", "format_report", "main", "predict_file",
           "read_checkpoint", "window_samples"]

KINDS = ("rig_classifier", "ias_cnn")
"""The kinds of checkpoint served."""
ORDER_MARGIN = 1.05
"""For an order-domain network: a window lasts this factor times the time the
network's input takes at the recording's mean speed (a slower stretch must still fill it)."""
RIG_ONLY = ("shaft_hz", "shaft_rpm", "bearing", "balls", "ball_d", "pitch_d", "contact_deg")
CNN_ONLY = ("input_rpm", "load_torque", "reference", "record_s")


def _flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def read_checkpoint(path):
    """The kind of a checkpoint and its classifier's description.

    Parameters
    ----------
    path : path-like
        A rig classifier's ``.npz`` or a CNN checkpoint.

    Returns
    -------
    (str, dict)
        ``"rig_classifier"`` and its meta, or ``"ias_cnn"`` and its ``meta``
        (:meth:`models.learned.cnn_diagnoser.CNNDiagnoser.meta`) with ``measured``:
        whether the network was trained on the IAS as the unit's encoder measures it
        (its run's ``config["data"]["measured"]``, ``train.py data.measured``; a
        checkpoint without a run's config, ``CNNDiagnoser.save``'s: False, the true IAS).

    Raises
    ------
    InputError
        If the file does not exist or is neither kind.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"--checkpoint {path}: no such file")
    try:  # both kinds are zip files; the rig classifier's holds a 'meta' array
        with np.load(path, allow_pickle=False) as data:
            if "meta" in getattr(data, "files", ()):
                from ..rig.classifier import FORMAT

                meta = json.loads(str(data["meta"]))
                if meta.get("format") == FORMAT:
                    return "rig_classifier", meta
    except (OSError, ValueError, zipfile.BadZipFile):
        pass
    from ..learned.checkpoint import load_checkpoint

    try:
        state = load_checkpoint(path)
    except ValueError:
        raise InputError(f"--checkpoint {path}: neither a rig classifier (.npz of "
                         "RigClassifier.save) nor a CNN checkpoint (train.py, "
                         "CNNDiagnoser.save)") from None
    meta = state.get("meta")
    if not meta or "preprocess" not in meta:
        raise InputError(f"--checkpoint {path}: a CNN checkpoint without its 'meta' "
                         "(network and preprocessing settings)")
    data = (state.get("config") or {}).get("data") or {}
    return "ias_cnn", {**meta, "measured": bool(meta.get("measured",
                                                         data.get("measured", False)))}


def _refuse_options(given: dict, names, kind: str, what: str) -> None:
    extra = [_flag(k) for k in names if given.get(k) is not None]
    if extra:
        raise InputError(f"{', '.join(extra)}: not read by this checkpoint, a {kind} "
                         f"({what})")


def _sampling_rate(rec, fs) -> float:
    if fs is not None:
        if not (isinstance(fs, (int, float)) and math.isfinite(fs) and fs > 0):
            raise InputError(f"--fs = {fs!r}: accepted a finite number > 0 Hz")
        return float(fs)
    if rec.fs is None:
        raise InputError(f"{rec.file}: no sampling rate in the file: give --fs HZ")
    return float(rec.fs)


# -- the rig classifier ---------------------------------------------------------------------

def _predict_rig(checkpoint, meta, rec, fs, options) -> dict:
    import sim

    from ..rig.classifier import CLASSES, FS_TOLERANCE, GEOMETRY, RigClassifier, geometry

    if rec.quantity == "ias" or rec.case is not None:
        raise InputError(f"{rec.file}: {rec.variable} is "
                         f"{'an IAS' if rec.quantity == 'ias' else 'a planet-bearing record'}"
                         ": accepted an accelerometer channel of a bearing whose inner race "
                         "turns (this checkpoint is a rig classifier)")
    fs = _sampling_rate(rec, fs)
    band = meta["band_hz"]
    if band is not None and band[1] >= fs / 2:
        raise InputError(f"fs = {fs:g} Hz (--fs or the file's) is too low for the rig "
                         f"classifier's band {band[0]:g}-{band[1]:g} Hz: accepted fs > "
                         f"{2 * band[1]:g} Hz")
    lo, hi = meta["fs_range_hz"]
    if not lo * (1 - FS_TOLERANCE) <= fs <= hi * (1 + FS_TOLERANCE):
        raise InputError(f"fs = {fs:g} Hz (--fs or the file's): accepted {lo:g}-{hi:g} Hz "
                         f"(+-{FS_TOLERANCE:.0%}), the sampling rates the rig classifier "
                         "was trained at")
    su = setup(rec, fs=fs, **{k: options.get(k) for k in RIG_ONLY})
    if su.bearing["turning"] != "inner":
        raise InputError(f"bearing {su.bearing['name']}: its {su.bearing['turning']} race "
                         "turns; accepted a bearing whose inner race turns at the shaft "
                         "speed (the rig classifier's kinematics)")
    b = su.bearing
    bearing = b["name"] if b["name"] in sim.NAMED_BEARINGS else sim.Bearing(
        n_balls=int(b["n_balls"]), ball_diameter=b["ball_diameter_m"],
        pitch_diameter=b["pitch_diameter_m"], contact_angle_deg=b["contact_angle_deg"])
    g = geometry(bearing)
    if not any(all(math.isclose(g[k], trained[k], rel_tol=1e-6) for k in GEOMETRY)
               for trained in meta["bearings"].values()):
        raise InputError(f"bearing {b['name']} ({b['n_balls']} balls, d = "
                         f"{b['ball_diameter_m'] * 1e3:.4g} mm, D = "
                         f"{b['pitch_diameter_m'] * 1e3:.4g} mm, contact "
                         f"{b['contact_angle_deg']:g} deg): accepted the geometry of a bearing "
                         f"this rig classifier was trained for: {', '.join(meta['bearings'])} "
                         "(--bearing NAME)")
    clf = RigClassifier.load(checkpoint)
    shaft_hz = float(su.shaft["hz"])
    try:
        trained_as = clf.check_inputs(rec.signal, fs, shaft_hz, bearing)
    except ValueError as exc:
        raise InputError(f"rig classifier: {exc}") from None
    from threadpoolctl import threadpool_limits

    with threadpool_limits(1, "openmp"):  # a few windows: threads only contend (9 s, not 8 ms,
        proba = clf.predict_proba(rec.signal, fs, shaft_hz, bearing)  # on a busy machine)
    labels = [CLASSES[i] for i in clf.decide(proba)]
    shares = {c: labels.count(c) / len(labels) for c in CLASSES}
    verdict = max(CLASSES, key=lambda c: (shares[c], -CLASSES.index(c)))
    window = int(round(clf.window * fs))
    return {
        "checkpoint": {"file": str(checkpoint), "kind": "rig_classifier",
                       "model": meta["model"], "trained_bearing": trained_as},
        "recording": _recording(rec, fs),
        "shaft": su.shaft, "bearing": su.bearing,
        "windows": {"count": len(labels), "samples": window, "duration_s": window / fs},
        "classes": list(CLASSES), "shares": shares,
        "verdict": {"class": verdict, "share": shares[verdict]},
        "per_window": {"class": labels, "probabilities": proba.tolist()}}


# -- the IAS CNN ----------------------------------------------------------------------------

def _needs(pre: dict) -> dict:
    """What a CNN's preprocessing needs beside the IAS."""
    reference = pre.get("healthy_reference")
    stored = bool(reference) and bool(reference.get("stored"))
    simulated = bool(reference) and not stored
    return {"input_rpm": simulated,
            "load_torque": simulated or "load_torque" in (pre.get("scalars") or ()),
            "reference": stored, "conditions": reference.get("conditions") if simulated
            else None}


def _ias(rec, what: str, fs_trained: float, fs) -> float:
    if rec.quantity == "acceleration":
        raise InputError(f"{rec.file}: {rec.variable} is an acceleration (vibration) "
                         f"recording: {what} must be the carrier IAS [rad/s] at "
                         f"{fs_trained:g} Hz (this checkpoint is an IAS CNN)")
    fs = _sampling_rate(rec, fs)
    if not math.isclose(fs, fs_trained, rel_tol=1e-9):
        raise InputError(f"fs = {fs:g} Hz ({what}: --fs or the file's): accepted "
                         f"{fs_trained:g} Hz, the sampling rate this IAS CNN was trained at")
    mean = float(rec.signal.mean())
    if not mean > 0:
        raise InputError(f"{rec.file}: {rec.variable} has mean {mean:.4g} rad/s: accepted the "
                         "carrier IAS itself, mean > 0 rad/s (not its fluctuation)")
    return fs


def window_samples(meta: dict, fs: float, mean_speed: float, record_s=None) -> int:
    """Samples of each window of a recording diagnosed as one record by a CNN.

    Parameters
    ----------
    meta : dict
        The checkpoint's meta.
    fs : float
        The recording's sampling rate [Hz] (the checkpoint's).
    mean_speed : float
        The recording's mean carrier IAS [rad/s].
    record_s : float, optional
        The window [s], as given (``--record-s``).

    Returns
    -------
    int
        Without ``record_s``: the training records' length ``meta["record_samples"]``,
        so that each window is read as those records were (its centre crop, its whole
        spectrum). A checkpoint written before ``train.py`` recorded that length: the
        network's input length ``meta["input_length"]`` at ``fs``, or, for an
        order-domain network, the time that many angle samples take at ``mean_speed``,
        times :data:`ORDER_MARGIN`.
    """
    pre = meta["preprocess"]
    if record_s is not None:
        if not (isinstance(record_s, (int, float)) and math.isfinite(record_s)
                and record_s > 0):
            raise InputError(f"--record-s = {record_s!r}: accepted a finite duration > 0 s")
        return int(round(record_s * fs))
    if meta.get("record_samples"):
        return int(meta["record_samples"])
    n = int(meta["input_length"])
    if pre.get("order_domain"):
        revolutions = n / int(pre["samples_per_rev"])
        return int(math.ceil(ORDER_MARGIN * revolutions * 2 * math.pi / mean_speed * fs))
    return n


def _windows(x: np.ndarray, n: int) -> np.ndarray:
    return x[:x.size // n * n].reshape(-1, n)


CNN_INPUTS = {
    "input_rpm": ("the input speed [rpm] of the operating condition", "VALUE",
                  "no simulated healthy reference"),
    "load_torque": ("the load torque [N m] of the operating condition", "VALUE",
                    "no load_torque scalar, no simulated healthy reference"),
    "reference": ("the unit's own healthy IAS recording at the same condition, a stored "
                  "healthy reference", "FILE", "no stored healthy reference"),
}
"""What an IAS CNN may read beside the carrier IAS: what it is, the flag's value, and why
a checkpoint that does not read it does not."""
UNITS = {"input_rpm": "rpm", "load_torque": "N m"}


def _file_inputs(rec) -> dict:
    """What a row of a dataset file holds of :data:`CNN_INPUTS` (None: not held)."""
    rpm, torque = rec.operating if rec.operating is not None else (None, None)
    return {"input_rpm": rpm, "load_torque": torque, "reference": rec.reference}


def _cnn_inputs(meta: dict, rec, options: dict) -> tuple[dict, dict]:
    """The values of what the IAS CNN reads beside the IAS, a flag over the file's.

    Returns ``(values, overridden)``: ``values[name]`` for each input the network reads
    (a flag's value, else the file's); ``overridden[name] = (given, file's)`` where a flag
    replaced what the file holds. Raises one InputError naming every flag the network
    does not read and every input missing, with all the network reads.
    """
    need, held = _needs(meta["preprocess"]), _file_inputs(rec)
    given = {name: options.get(name) for name in CNN_INPUTS}
    read = [name for name in CNN_INPUTS if need[name]]
    extra = [name for name in CNN_INPUTS if given[name] is not None and not need[name]]
    missing = [name for name in read if given[name] is None and held[name] is None]
    if extra or missing:
        problems = [f"{_flag(n)}: not read by this IAS CNN ({CNN_INPUTS[n][2]} in its meta)"
                    for n in extra]
        if missing:
            problems.append(f"{', '.join(_flag(n) for n in missing)}: missing")
        reads = " and ".join(f"{CNN_INPUTS[n][0]} ({_flag(n)} {CNN_INPUTS[n][1]})"
                             for n in read)
        if rec.operating is None:  # not a dataset row
            where = "; a row of a dataset file (FILE --row N) gives them from the file"
        elif "reference" in missing:
            where = f"; {rec.file} holds no healthy references"
        else:
            where = ""
        raise InputError(f"{'; '.join(problems)}: this IAS CNN reads, beside the carrier IAS "
                         f"[rad/s] at {float(meta['fs']):g} Hz, "
                         f"{reads or 'nothing else'}{where if read else ''}")
    values = {n: given[n] if given[n] is not None else held[n] for n in read}
    overridden = {n: (given[n], held[n]) for n in read
                  if given[n] is not None and held[n] is not None}
    return values, overridden


def _predict_cnn(checkpoint, meta, rec, fs, options, device) -> dict:
    pre = meta["preprocess"]
    need = _needs(pre)
    values, overridden = _cnn_inputs(meta, rec, options)
    rpm, torque = values.get("input_rpm"), values.get("load_torque")
    for name, value in (("input_rpm", rpm), ("load_torque", torque)):
        if value is not None and not (isinstance(value, (int, float))
                                      and math.isfinite(value) and value >= 0):
            raise InputError(f"{_flag(name)} = {value!r}: accepted a finite number >= 0")
    if need["conditions"] is not None:
        known = [tuple(float(v) for v in c) for c in need["conditions"]]
        if not any(math.isclose(rpm, s, rel_tol=1e-9, abs_tol=1e-9)
                   and math.isclose(torque, t, rel_tol=1e-9, abs_tol=1e-9) for s, t in known):
            listed = ", ".join(f"({s:g} rpm, {t:g} N m)" for s, t in known[:8])
            raise InputError(f"--input-rpm {rpm:g} --load-torque {torque:g} (flags or the "
                             f"file's): accepted one of the conditions of this IAS CNN's "
                             f"healthy reference: {listed}{' ...' if len(known) > 8 else ''}")
    fs_trained = float(meta["fs"])
    fs = _ias(rec, "the recording", fs_trained, fs)
    mean = float(rec.signal.mean())
    n = window_samples(meta, fs, mean, options.get("record_s"))
    least = int(meta["input_length"]) if not pre.get("order_domain") else 64
    if n < least:
        raise InputError(f"--record-s {options['record_s']:g}: {n} samples at {fs:g} Hz; "
                         f"accepted >= {least / fs:.4g} s, the network's input "
                         f"({least} samples)")
    spectrum = pre.get("record_spectrum")
    if spectrum and not pre.get("order_domain") and n > int(spectrum["nfft"]):
        raise InputError(f"a window of {n} samples is longer than the record spectrum's nfft "
                         f"= {spectrum['nfft']}: accepted --record-s <= "
                         f"{int(spectrum['nfft']) / fs:.4g} s")
    if rec.signal.size < n:
        raise InputError(f"{rec.file}: {rec.variable} has {rec.signal.size} samples "
                         f"({rec.signal.size / fs:.4g} s): accepted >= {n} samples "
                         f"({n / fs:.4g} s), one window diagnosed as a record")
    windows = _windows(rec.signal, n)
    references = reference_name = None
    if need["reference"]:
        runs = _healthy_runs(meta, rec, values, options)
        per_run = []
        for ref, what in runs:
            _ias(ref, what, fs_trained, fs)
            if ref.signal.size < n:
                raise InputError(f"{what} {ref.file}: {ref.signal.size} samples: accepted "
                                 f">= {n} samples ({n / fs:.4g} s), one window")
            ref_windows = _windows(ref.signal, n)
            per_run.append(ref_windows[np.arange(len(windows)) % len(ref_windows)])
        # (windows, n) for one run; (windows, runs, n) for a network that averages several
        references = per_run[0] if len(per_run) == 1 else np.stack(per_run, axis=1)
        reference_name = "; ".join(
            str(r.file) if w.startswith("the --reference") else f"{r.file}: {r.variable}"
            for r, w in runs)
    operating = None
    if need["load_torque"]:
        operating = np.tile([np.nan if rpm is None else float(rpm), float(torque)],
                        (len(windows), 1))

    from datasets.labels import class_id, class_name

    from ..base import Records
    from ..learned.cnn_diagnoser import CNNDiagnoser
    from ..learned.training import diagnosis_of

    try:
        diag = CNNDiagnoser.from_checkpoint(checkpoint, device=device)
        records = Records(windows, fs, operating, references)
        scores, logits = diag.record_outputs(records)
    except ValueError as exc:
        raise InputError(f"IAS CNN: {exc}") from None
    diagnosis = diagnosis_of(scores, logits, diag.thresholds_)
    share = diagnosis.kinds.mean(axis=0)
    kinds = {k: {"share": float(share[i]), "mean_probability": float(scores[:, i].mean()),
                 "present": bool(share[i] >= 0.5), "threshold": float(diag.thresholds_[i])}
             for i, k in enumerate(FAULT_KINDS)}
    present = [k for k in FAULT_KINDS if kinds[k]["present"]]
    return {
        "checkpoint": {"file": str(checkpoint), "kind": "ias_cnn", "fs_hz": fs_trained,
                       "input_length": int(meta["input_length"]),
                       "order_domain": bool(pre.get("order_domain"))},
        "recording": _recording(rec, fs),
        "ias": "as given" if rec.measured is None else
               "measured by the file's encoder" if rec.measured else "true IAS",
        "operating": None if operating is None else {
            "input_rpm": rpm, "load_torque_nm": torque,
            "from_file": [n for n in ("input_rpm", "load_torque")
                          if n in values and options.get(n) is None]},
        "reference": reference_name,
        "reference_runs": int(pre.get("reference_runs") or 1) if need["reference"] else None,
        "overridden": {n: {"given": given if n != "reference"
                           else "; ".join(map(str, _reference_files(given))),
                           "file": held if n != "reference" else
                           f"{rec.file}: {rec.variable.replace('signals', 'references', 1)}"}
                       for n, (given, held) in overridden.items()},
        "windows": {"count": len(windows), "samples": n, "duration_s": n / fs},
        "kinds": kinds, "compound_type": class_name(class_id(present)),
        "per_window": {"probabilities": scores.tolist(),
                       "present": diagnosis.kinds.astype(int).tolist()}}


def _reference_files(given) -> list:
    """``--reference``'s files: none, one path, or several."""
    if given is None:
        return []
    return [given] if isinstance(given, (str, Path)) else list(given)


def _healthy_runs(meta: dict, rec, values: dict, options: dict) -> list:
    """The healthy runs a stored-reference network reads a record against, each
    ``(Recording, what it is)``: ``data.reference_runs`` of them (one, or several it
    averages), the ``--reference`` files, or a dataset row's own reference and, for more,
    those of the next records of its unit at its condition
    (:func:`datasets.healthy_reference.reference_runs`, as the network was trained)."""
    runs = int(meta["preprocess"].get("reference_runs") or 1)
    measure = bool(meta["measured"])
    files = _reference_files(options.get("reference"))
    if files:
        if len(files) != runs:
            raise InputError(f"--reference: {len(files)} file(s): accepted {runs}, the "
                             "healthy runs of the unit at the record's condition this IAS "
                             f"CNN reads (data.reference_runs = {runs})")
        return [(read_recording(f, options.get("variable"), measure=measure),
                 f"the --reference {f}") for f in files]
    variable = rec.variable.replace("signals", "references", 1)
    own = Recording(signal=values["reference"], fs=rec.fs, shaft_hz=None, speed_source="",
                    quantity="ias", file=rec.file, variable=variable)
    out = [(own, "the file's reference")]
    if runs > 1:
        import h5py

        from datasets.healthy_reference import reference_runs

        with h5py.File(rec.file, "r") as f:
            units = f["records/unit"][:]
            conditions = np.column_stack([f["operating/input_speed_rpm"][:],
                                          f["operating/load_torque"][:]])
        for j in reference_runs(units, conditions, runs, rows=[options["row"]])[0][1:]:
            other = read_recording(rec.file, options.get("variable"), int(j), reference=True,
                                   measure=measure)
            out.append((Recording(signal=other.reference, fs=other.fs, shaft_hz=None,
                                  speed_source="", quantity="ias", file=rec.file,
                                  variable=other.variable.replace("signals", "references",
                                                                  1)),
                        f"the file's reference of row {int(j)}"))
    return out


def _recording(rec, fs) -> dict:
    return {"file": rec.file, "variable": rec.variable, "samples": int(rec.signal.size),
            "fs_hz": fs, "duration_s": rec.signal.size / fs, "quantity": rec.quantity}


def predict_file(path, checkpoint, *, variable=None, row=None, fs=None, device="auto",
                 **options) -> dict:
    """Read, check and diagnose one recording with a trained classifier; the JSON-ready report.

    Parameters
    ----------
    path : path-like
        The recording (:func:`models.recordings.read.read_recording`).
    checkpoint : path-like
        A rig classifier (``.npz``) or an IAS CNN checkpoint (module docstring).
    variable, row
        See :func:`models.recordings.read.read_recording` (``variable`` names the
        ``reference``'s signal too).
    fs : float, optional
        Sampling rate [Hz], where the file holds none (or to override it).
    device : str
        The CNN's device: ``"auto"``, ``"cpu"`` or ``"cuda"``.
    **options
        For a rig classifier: :func:`models.recordings.setup.setup`'s ``shaft_hz`` [Hz],
        ``shaft_rpm`` [rpm], ``bearing``, ``balls``, ``ball_d`` [m], ``pitch_d`` [m],
        ``contact_deg`` [deg]. For an IAS CNN: ``input_rpm`` [rpm], ``load_torque``
        [N m], ``reference`` (path of the unit's healthy IAS recording, or a list of as
        many as the network averages, ``data.reference_runs``), ``record_s``
        (the window [s], :func:`window_samples`); a dataset row's own condition and
        reference stand in for those not given. None counts as not given.

    Returns
    -------
    dict
        JSON-ready: ``checkpoint`` (its kind), ``recording``, ``windows`` (count,
        samples, duration [s]), ``per_window``; for a rig classifier ``shaft``,
        ``bearing``, ``shares`` (per class) and ``verdict`` (``class``, ``share``);
        for an IAS CNN ``ias`` (what was read of a dataset row: ``"measured by the
        file's encoder"`` or ``"true IAS"``, as the network was trained; another
        recording ``"as given"``), ``operating`` (``from_file``: the values the file gave),
        ``reference``, ``overridden`` (per flag given over the file's value, ``given`` and
        ``file``), ``kinds`` (per fault kind its
        ``share`` of windows, ``mean_probability``, ``present``, ``threshold``) and
        ``compound_type``.

    Raises
    ------
    InputError
        For any bad input, before the classification starts.
    """
    unknown = set(options) - set(RIG_ONLY) - set(CNN_ONLY)
    if unknown:
        raise TypeError(f"predict_file() got unexpected options {sorted(unknown)}")
    kind, meta = read_checkpoint(checkpoint)
    if kind == "rig_classifier":
        _refuse_options(options, CNN_ONLY, "rig classifier",
                        "a vibration recording with its sampling rate, shaft speed and "
                        "bearing")
    else:
        _refuse_options(options, RIG_ONLY, "planet-bearing IAS CNN",
                        f"the carrier IAS [rad/s] at {float(meta['fs']):g} Hz; "
                        "--input-rpm, --load-torque, --reference as its meta says")
    stored = kind == "ias_cnn" and _needs(meta["preprocess"])["reference"]
    measure = kind == "ias_cnn" and meta["measured"]  # a dataset row, as trained on
    rec = read_recording(path, variable, row, reference=stored, measure=measure)
    if kind == "rig_classifier":
        return _predict_rig(checkpoint, meta, rec, fs, options)
    return _predict_cnn(checkpoint, meta, rec, fs, {**options, "variable": variable,
                                                     "row": row}, device)


def format_report(report: dict) -> str:
    """The printed table."""
    r, w = report["recording"], report["windows"]
    lines = [f"recording   {r['file']}: {r['variable']}, {r['samples']} samples at "
             f"{r['fs_hz']:g} Hz ({r['duration_s']:.3g} s)",
             f"checkpoint  {report['checkpoint']['file']} "
             f"({report['checkpoint']['kind'].replace('_', ' ')})",
             f"windows     {w['count']} of {w['samples']} samples ({w['duration_s']:.4g} s)"]
    if report["checkpoint"]["kind"] == "rig_classifier":
        s, b = report["shaft"], report["bearing"]
        lines += [f"shaft       {s['hz']:.4g} Hz = {s['rpm']:.5g} rpm ({s['source']})",
                  f"bearing     {b['name']}", "",
                  f"{'class':<10}{'share':>7}"]
        lines += [f"{c:<10}{report['shares'][c]:>7.2f}" for c in report["classes"]]
        v = report["verdict"]
        lines += ["", f"verdict: {v['class']} ({v['share']:.0%} of the windows)"]
        return "\n".join(lines)
    lines.append(f"ias         {report['ias']}")
    if report["operating"] is not None:
        op = report["operating"]
        rpm = "-" if op["input_rpm"] is None else f"{op['input_rpm']:g} rpm"
        source = " (the file's)" if op.get("from_file") else ""
        lines.append(f"operating   {rpm}, {op['load_torque_nm']:g} N m{source}")
    if report["reference"] is not None:
        lines.append(f"reference   {report['reference']}")
    if report.get("overridden"):  # one line: the flags given over the file's values
        lines.append("overridden  " + "; ".join(
            f"{_flag(n)} {e['given']} over the file's {e['file']}" if n == "reference" else
            f"{_flag(n)} {e['given']:g} {UNITS[n]} over the file's {e['file']:g} {UNITS[n]}"
            for n, e in report["overridden"].items()))
    lines += ["", f"{'fault kind':<20}{'share':>7}{'mean p':>8}  verdict"]
    for k, e in report["kinds"].items():
        lines.append(f"{k:<20}{e['share']:>7.2f}{e['mean_probability']:>8.3f}  "
                     f"{'PRESENT' if e['present'] else '-'}")
    lines += ["", f"compound type: {report['compound_type']}"]
    return "\n".join(lines)


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="python -m models.predict",
        description="Diagnose a recording with a trained classifier: a rig classifier "
                    "(.npz; a vibration recording, its sampling rate, shaft speed and "
                    "bearing) or a planet-bearing IAS CNN (train.py checkpoint; the carrier "
                    "IAS [rad/s], and the operating condition or the unit's healthy "
                    "recording as its meta says). Per window, then a verdict.")
    add_recording_arguments(ap, ias=False)
    ap.add_argument("--checkpoint", required=True,
                    help="a rig classifier (.npz of RigClassifier.save) or an IAS CNN "
                         "checkpoint (train.py, CNNDiagnoser.save)")
    ap.add_argument("--input-rpm", type=float,
                    help="IAS CNN: the input speed of the operating condition [rpm] "
                         "(a dataset row's own by default)")
    ap.add_argument("--load-torque", type=float,
                    help="IAS CNN: the load torque of the operating condition [N m] "
                         "(a dataset row's own by default)")
    ap.add_argument("--reference", nargs="+", metavar="FILE",
                    help="IAS CNN: the unit's own healthy IAS recording at the same "
                         "condition (a stored healthy reference; a dataset row's own by "
                         "default); as many as the network averages (data.reference_runs)")
    ap.add_argument("--record-s", type=float,
                    help="IAS CNN: each window diagnosed as a record [s] (default: the "
                         "network's input length)")
    ap.add_argument("--device", default="auto", choices=("auto", "cpu", "cuda"),
                    help="IAS CNN: where it runs (default: auto)")
    ap.add_argument("--json", action="store_true", help="print the report as JSON")
    return ap


def main(argv=None) -> int:
    """Command-line entry point; returns the exit status."""
    args = _parser().parse_args(argv)
    return report_or_refuse("predict", lambda: predict_file(
        args.file, args.checkpoint, variable=args.variable, row=args.row, fs=args.fs,
        device=args.device, shaft_hz=args.shaft_hz, shaft_rpm=args.shaft_rpm,
        bearing=args.bearing, balls=args.balls, ball_d=args.ball_d, pitch_d=args.pitch_d,
        contact_deg=args.contact_deg, input_rpm=args.input_rpm,
        load_torque=args.load_torque, reference=args.reference, record_s=args.record_s),
        args.json, format_report)


if __name__ == "__main__":
    sys.exit(main())
