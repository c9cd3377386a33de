"""Diagnose one recording: ``python -m models.diagnose FILE [options]`` or :func:`diagnose_file`.

Reads a vibration or IAS recording (.mat, .npy, .npz, .csv, a simulation
record of :mod:`sim.record`, a row of a :mod:`datasets` file;
:mod:`models.recordings.read`), computes the bearing's fault frequencies
(:mod:`models.recordings.setup`: a bearing of :data:`sim.bearings.NAMED_BEARINGS`
or given by its numbers), demodulates the signal and judges each fault family
in its envelope spectrum (:mod:`models.classical.line_test`, whose docstring states the
method and its thresholds). The command prints a table (or, with ``--json``,
the same as JSON) and writes the envelope spectrum as a figure with every
family marked (:mod:`models.recordings.figure`). :func:`diagnose_file` is the
library call, the command a thin wrapper of it.

Exit status: 0 on success, 2 on bad input (one line on stderr, before any
analysis).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from sim.bearing_kinematics import FAMILIES, LABELS
from sim.bearings import NAMED_BEARINGS, TURNING
from sim.parameters import PARTS, ParameterError

from ..classical.line_test import ALPHA, PREWHITENING, analyse, check_band, choose_prewhitening
from ..errors import InputError
from .figure import write_figure
from .read import Recording, read_recording
from .setup import Setup, setup

__all__ = ["InputError", "Recording", "Setup", "add_recording_arguments", "diagnose_file",
           "format_report", "main", "read_recording", "setup"]


def diagnose_file(path, *, variable=None, row=None, band=None, prewhiten=None, out=None,
                  figure=True, **options) -> dict:
    """Read, check and diagnose one recording; the JSON-ready report.

    Parameters
    ----------
    path : path-like
        The recording (:func:`read_recording`).
    variable, row
        See :func:`read_recording`.
    band : None, "auto", "full", "sk" or (float, float)
        Demodulation band (:func:`models.classical.line_test.choose_band`); None chooses it.
    prewhiten : None, "auto", "cepstrum" or "none"
        Cepstral prewhitening (:func:`models.classical.line_test.choose_prewhitening`); None
        chooses it.
    out : path-like, optional
        Folder of the figure (default: the current one).
    figure : bool
        Write the figure ``<out>/<stem>_envelope.png``.
    **options
        :func:`models.recordings.setup.setup`'s keywords (fs, shaft_hz, shaft_rpm,
        ias, bearing, balls, ball_d, pitch_d, contact_deg, turning, outer_hz).

    Returns
    -------
    dict
        JSON-ready: ``recording``, ``shaft``, ``bearing``, ``kinematics``, what
        :func:`models.classical.line_test.analyse` reports (``band``, ``method``,
        ``families``, ``faults``, ``verdict``) and ``figure`` (its path, or None).

    Raises
    ------
    InputError
        For any bad input, before the analysis starts.
    """
    rec = read_recording(path, variable, row)
    su = setup(rec, **options)
    band = check_band(band, su.fs)
    prewhiten = choose_prewhitening(prewhiten, su.quantity)
    report, spectra = analyse(rec.signal, su.fs, su.kinematics, quantity=su.quantity,
                              band=band, prewhiten=prewhiten)
    x = rec.signal
    report = {
        "recording": {"file": rec.file, "variable": rec.variable, "samples": int(x.size),
                      "fs_hz": su.fs, "duration_s": x.size / su.fs, "quantity": su.quantity},
        "shaft": su.shaft, "bearing": su.bearing, "kinematics": su.kinematics.as_dict(),
        **report, "figure": None}
    if figure:
        tag = "".join(c if c.isalnum() or c in "._-" else "_" for c in str(variable))
        stem = (Path(rec.file).stem + (f"_{tag}" if variable is not None else "")
                + (f"_row{row}" if row is not None else ""))
        title = (f"{Path(rec.file).name}: {rec.variable}, {x.size / su.fs:.3g} s at "
                 f"{su.fs:g} Hz; {su.shaft['name']} {su.shaft['hz']:.4g} Hz "
                 f"({su.shaft['source']}); bearing {su.bearing['name']}, "
                 f"{su.bearing['turning']} race turning")
        report["figure"] = str(write_figure(Path(out or ".") / f"{stem}_envelope.png", x,
                                            su.fs, su.kinematics, report, spectra, title))
    return report


def format_report(report: dict) -> str:
    """The printed table."""
    r, s, b = report["recording"], report["shaft"], report["bearing"]
    band = report["band"]
    where = ("full band" if band["low_hz"] is None
             else f"{band['low_hz']:.0f}-{band['high_hz']:.0f} Hz")
    lines = [
        f"recording  {r['file']}: {r['variable']}, {r['samples']} samples at {r['fs_hz']:g} Hz "
        f"({r['duration_s']:.3g} s), {r['quantity']}",
        f"{s['name']:<10} {s['hz']:.4g} Hz = {s['rpm']:.5g} rpm ({s['source']})",
        f"bearing    {b['name']}: {b['n_balls']} balls, d = {b['ball_diameter_m'] * 1e3:.4g} mm, "
        f"D = {b['pitch_diameter_m'] * 1e3:.4g} mm, contact {b['contact_angle_deg']:g} deg, "
        f"{b['turning']} race turning",
        f"band       {where}: {band['criterion']}, prewhitening {band['prewhitening']} "
        f"(spectral kurtosis {band['spectral_kurtosis']:.2f})",
        f"threshold  alpha = {ALPHA}: the larger of the noise threshold and the clutter "
        f"threshold {report['method']['clutter_threshold_db']:.1f} dB "
        f"({report['method']['decoys']} decoys)",
        "",
        f"{'family':<11}{'f0 [Hz]':>9}{'order':>8}{'found [Hz]':>12}{'strength':>10}"
        f"{'threshold':>11}{'margin':>8}  verdict",
    ]
    for family in FAMILIES:
        e = report["families"][family]
        strength = ("   n/a   " if e["strength_db"] is None
                    else f"{e['strength_db']:>7.1f} dB")
        head = (f"{LABELS[family]:<11}{e['frequency_hz']:>9.3f}{e['order']:>8.4f}"
                f"{e['found_hz']:>12.3f}{strength:>10}")
        if family in PARTS:
            lines.append(f"{head}{e['threshold_db']:>8.1f} dB{e['margin_db']:>+8.1f}  "
                         f"{'FAULT' if e['present'] else '-'}")
        else:
            lines.append(f"{head}{'':>19}  (information)")
    lines += ["", f"verdict: {report['verdict']}"]
    if report.get("figure"):
        lines.append(f"figure:  {report['figure']}")
    return "\n".join(lines)


def add_recording_arguments(ap: argparse.ArgumentParser, *, ias: bool = True
                            ) -> argparse.ArgumentParser:
    """Add the recording, sampling-rate, shaft-speed and bearing options to a parser.

    The options :func:`read_recording` and :func:`models.recordings.setup.setup` read,
    shared by ``python -m models.diagnose`` and ``python -m models.predict``: the
    positional ``file``, ``--variable``, ``--row``, ``--fs`` [Hz], one of
    ``--shaft-hz`` [Hz], ``--shaft-rpm`` [rpm] (and ``--ias`` where ``ias``),
    ``--bearing NAME`` or ``--balls``, ``--ball-d`` [m], ``--pitch-d`` [m],
    ``--contact-deg`` [deg].

    Parameters
    ----------
    ap : argparse.ArgumentParser
        The parser, changed in place.
    ias : bool
        Add ``--ias`` (the signal is the reference shaft's IAS) to the speed options.

    Returns
    -------
    argparse.ArgumentParser
        ``ap``.
    """
    ap.add_argument("file", help=".mat, .npy, .npz, .csv, or an HDF5 sim record / dataset")
    ap.add_argument("--variable", help="variable, struct field (struct.field), column or "
                                       "channel; default: the obvious one")
    ap.add_argument("--row", type=int, help="record of a dataset file, or planet row of a "
                                            "per-planet channel")
    ap.add_argument("--fs", type=float, help="sampling rate [Hz] (default: from the file)")
    speed = ap.add_mutually_exclusive_group()
    speed.add_argument("--shaft-hz", type=float, help="reference shaft speed [Hz]")
    speed.add_argument("--shaft-rpm", type=float, help="reference shaft speed [rpm]")
    if ias:
        speed.add_argument("--ias", action="store_true",
                           help="the signal is the reference shaft's IAS [rad/s]: speed from "
                                "its mean, demodulated whole")
    ap.add_argument("--bearing", help="named bearing (sim.bearings): "
                                      f"{', '.join(sorted(NAMED_BEARINGS))}")
    ap.add_argument("--balls", type=int, help="number of rolling elements")
    ap.add_argument("--ball-d", type=float, help="ball diameter [m]")
    ap.add_argument("--pitch-d", type=float, help="pitch diameter [m]")
    ap.add_argument("--contact-deg", type=float, help="contact angle [deg] (default 0)")
    return ap


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="python -m models.diagnose",
        description="Envelope diagnosis of a bearing recording: fault frequencies, cepstral "
                    "prewhitening, each fault family's line over its background in the "
                    "envelope spectrum and its verdict (see the module docstring for the "
                    "thresholds).")
    add_recording_arguments(ap)
    ap.add_argument("--turning", choices=TURNING,
                    help="which race turns at the shaft speed (default: the bearing's)")
    ap.add_argument("--outer-hz", type=float,
                    help="with --turning both: the outer race's signed speed [Hz]")
    ap.add_argument("--band", nargs="+", metavar="BAND",
                    help="demodulation band: LO HI [Hz], full or sk (default: full; sk "
                         "without prewhitening)")
    ap.add_argument("--prewhiten", choices=PREWHITENING,
                    help="cepstral prewhitening before the envelope (default: cepstrum, "
                         "none for an IAS)")
    ap.add_argument("--out", default=".", help="folder of the figure (default: .)")
    ap.add_argument("--no-figure", action="store_true", help="write no figure")
    ap.add_argument("--json", action="store_true", help="print the report as JSON")
    return ap


def _band(values):
    if values is None:
        return None
    if len(values) == 1 and values[0] in ("full", "sk", "auto"):
        return values[0]
    try:
        if len(values) == 2:
            return float(values[0]), float(values[1])
    except ValueError:
        pass
    raise InputError(f"--band {' '.join(values)}: accepted LO HI [Hz], 'full' or 'sk'")


def main(argv=None) -> int:
    """Command-line entry point; returns the exit status."""
    args = _parser().parse_args(argv)
    return report_or_refuse("diagnose", lambda: diagnose_file(
        args.file, variable=args.variable, row=args.row, band=_band(args.band),
        prewhiten=args.prewhiten, out=args.out, figure=not args.no_figure, fs=args.fs,
        shaft_hz=args.shaft_hz, shaft_rpm=args.shaft_rpm, ias=args.ias,
        bearing=args.bearing, balls=args.balls, ball_d=args.ball_d, pitch_d=args.pitch_d,
        contact_deg=args.contact_deg, turning=args.turning, outer_hz=args.outer_hz),
        args.json, format_report)


def report_or_refuse(prog: str, make_report, as_json: bool, format_report) -> int:
    """A command's report printed (JSON or ``format_report``'s text), exit status 0; or
    bad input refused on one stderr line naming ``prog``, exit status 2."""
    try:
        report = make_report()
    except (InputError, ParameterError) as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(report, indent=2) if as_json else format_report(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
