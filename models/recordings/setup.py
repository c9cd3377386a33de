"""Sampling rate, shaft speed, bearing and fault frequencies of a recording: :func:`setup`.

What the line test (:mod:`models.classical.line_test`) needs besides the signal. The
bearing is a name of the one registry, :data:`sim.bearings.NAMED_BEARINGS`, or
its geometry given by numbers; its fault frequencies come from
:func:`sim.bearing_kinematics.bearing_kinematics`. Every failure is an
:class:`models.errors.InputError` naming the option or the file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sim.bearing_kinematics import BearingKinematics, bearing_kinematics, check_geometry
from sim.bearings import NAMED_BEARINGS, TURNING, named_bearing
from sim.parameters import PARTS, ParameterError

from ..classical.line_test import DRAWN_HARMONICS
from ..errors import InputError
from .read import Recording

MIN_PERIODS = 20
"""Fewest periods of the lowest fault frequency accepted in a record (the local
background of a line is then the median of at least 20 lines)."""


@dataclass(frozen=True)
class Setup:
    """Everything the analysis needs besides the signal.

    Attributes
    ----------
    fs : float
        Sampling rate [Hz].
    kinematics : sim.bearing_kinematics.BearingKinematics
        The bearing's fault frequencies at the recording's race speeds [Hz].
    bearing, shaft : dict
        JSON-ready descriptions of the bearing (name, geometry [m], turning
        race) and of the reference shaft (name, speed [Hz] and [rpm], source).
    quantity : str
        ``acceleration``, ``ias`` or ``signal``.
    """

    fs: float
    kinematics: BearingKinematics
    bearing: dict
    shaft: dict
    quantity: str

def _positive(name, value, unit):
    if value is None:
        return None
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise InputError(f"{name} = {value!r}: accepted a finite number > 0 {unit}")
    return float(value)


def _bearing(args_bearing, numbers, default=None):
    """(name, n_balls, d, D, alpha, turning) from a registry name or numbers."""
    n, d, big_d, alpha = numbers
    if args_bearing is not None and any(v is not None for v in (n, d, big_d)):
        raise InputError("give either --bearing or --balls/--ball-d/--pitch-d, not both")
    if args_bearing is not None:
        try:
            named = named_bearing(args_bearing)
        except ValueError:
            raise InputError(f"--bearing {args_bearing!r}: accepted one of "
                             f"{', '.join(sorted(NAMED_BEARINGS))} (sim.bearings), or give "
                             "--balls, --ball-d and --pitch-d") from None
        b = named.bearing
        return (named.name, b.n_balls, b.ball_diameter, b.pitch_diameter, b.contact_angle_deg,
                named.turning)
    if any(v is not None for v in (n, d, big_d)):
        missing = [flag for flag, v in (("--balls", n), ("--ball-d", d), ("--pitch-d", big_d))
                   if v is None]
        if missing:
            raise InputError(f"a bearing by its numbers needs {', '.join(missing)} too")
        alpha = 0.0 if alpha is None else alpha
        try:
            check_geometry(n, d, big_d, alpha)
        except ParameterError as exc:
            raise InputError(f"impossible bearing: {exc}") from None
        return ("custom", n, d, big_d, alpha, "inner")
    if default is not None:
        return default
    raise InputError("no bearing: give --bearing NAME (one of "
                     f"{', '.join(sorted(NAMED_BEARINGS))}) or --balls N --ball-d M --pitch-d M")


def setup(rec: Recording, *, fs=None, shaft_hz=None, shaft_rpm=None, ias=False,
          bearing=None, balls=None, ball_d=None, pitch_d=None, contact_deg=None,
          turning=None, outer_hz=None) -> Setup:
    """Sampling rate, shaft speed, bearing and fault frequencies of a recording.

    Our own records (``rec.case`` set) use their planetary kinematics: the
    reference shaft is the carrier, read off the IAS mean (as the envelope
    baseline does) or the record's operating point for an acceleration, and
    the planet bearing's outer race turns at f_c z_r / z_p in the carrier
    frame. Options given explicitly override what the file says.

    Raises
    ------
    InputError
        For a missing or bad sampling rate or speed, an impossible bearing,
        or a record too short or too coarsely sampled for its fault frequencies.
    """
    fs = _positive("--fs", fs, "Hz") or rec.fs
    if fs is None:
        raise InputError(f"{rec.file}: no sampling rate in the file: give --fs HZ")
    fs = _positive("sampling rate", fs, "Hz")
    given = [name for name, v in (("--shaft-hz", shaft_hz), ("--shaft-rpm", shaft_rpm),
                                  ("--ias", ias or None)) if v is not None]
    if len(given) > 1:
        raise InputError(f"give one shaft speed, not {' and '.join(given)}")
    speed, source = None, ""
    if shaft_hz is not None:
        speed, source = _positive("--shaft-hz", shaft_hz, "Hz"), "--shaft-hz"
    elif shaft_rpm is not None:
        speed = _positive("--shaft-rpm", shaft_rpm, "rpm") / 60.0
        source = f"--shaft-rpm {shaft_rpm:g}"
    elif ias or (rec.case is not None and rec.quantity == "ias"):
        mean = float(rec.signal.mean())
        if not (math.isfinite(mean) and mean > 0):
            raise InputError(f"{rec.file}: the IAS has mean {mean:.4g} rad/s: accepted > 0 "
                             "(an IAS is the speed itself, not its fluctuation)")
        speed, source = mean / (2 * math.pi), "the IAS mean"
        if rec.case is not None and rec.variable.startswith("sun_ias"):
            gb = rec.case.gearbox
            speed *= gb.z_sun / (gb.z_sun + gb.z_ring)
            source = "the sun IAS mean, through the gear ratio"
    elif rec.case is not None:
        gb = rec.case.gearbox
        speed = rec.case.operating.input_speed_rpm / 60 * gb.z_sun / (gb.z_sun + gb.z_ring)
        source = "the record's operating point"
    elif rec.shaft_hz is not None:
        speed, source = _positive("shaft speed in the file", rec.shaft_hz, "Hz"), \
            rec.speed_source
    if speed is None:
        raise InputError(f"{rec.file}: no shaft speed in the file: give --shaft-hz HZ, "
                         "--shaft-rpm RPM, or --ias if the signal is the shaft's IAS")
    quantity = "ias" if ias else rec.quantity

    if rec.case is not None:  # our planet bearing, in the carrier frame
        b = rec.case.bearing
        default = ("record", b.n_balls, b.ball_diameter, b.pitch_diameter,
                   b.contact_angle_deg, "outer")
        name, n, d, big_d, alpha, _ = _bearing(bearing, (balls, ball_d, pitch_d, contact_deg),
                                               default)
        if turning not in (None, "outer"):
            raise InputError(f"--turning {turning}: in a planet bearing the outer race turns "
                             "(seen from the carrier)")
        gb = rec.case.gearbox
        inner, outer, turning = 0.0, speed * gb.z_ring / gb.z_planet, "outer"
        shaft = {"name": "carrier", "hz": speed, "rpm": 60 * speed, "source": source}
    else:
        name, n, d, big_d, alpha, default_turning = _bearing(
            bearing, (balls, ball_d, pitch_d, contact_deg))
        turning = turning or default_turning
        if turning not in TURNING:
            raise InputError(f"--turning {turning!r}: accepted one of {TURNING}")
        if turning == "both":
            if outer_hz is None:
                raise InputError("--turning both needs --outer-hz (the outer race's speed, "
                                 "signed, Hz; the shaft speed is the inner race's)")
            inner, outer = speed, float(outer_hz)
        elif outer_hz is not None:
            raise InputError("--outer-hz applies with --turning both only")
        else:
            inner, outer = (speed, 0.0) if turning == "inner" else (0.0, speed)
        shaft = {"name": "shaft", "hz": speed, "rpm": 60 * speed, "source": source}
    try:
        kin = bearing_kinematics(n, d, big_d, alpha, inner_hz=inner, outer_hz=outer,
                                 reference_hz=speed)
    except ParameterError as exc:
        raise InputError(f"impossible bearing or speeds: {exc}") from None
    f0 = [kin.frequency(part) for part in PARTS]
    duration = rec.signal.size / fs
    if duration * min(f0) < MIN_PERIODS:
        raise InputError(
            f"{rec.file}: the signal lasts {duration:.4g} s, {duration * min(f0):.3g} periods "
            f"of the lowest fault frequency ({min(f0):.4g} Hz): accepted >= {MIN_PERIODS} "
            f"periods, {MIN_PERIODS / min(f0):.4g} s")
    if fs / 2 <= (DRAWN_HARMONICS + 0.5) * max(f0):
        raise InputError(
            f"fs = {fs:g} Hz is too low: the envelope spectrum must reach "
            f"{DRAWN_HARMONICS + 0.5:g} x {max(f0):.4g} Hz (the highest fault frequency); "
            f"accepted fs > {2 * (DRAWN_HARMONICS + 0.5) * max(f0):.4g} Hz")
    return Setup(fs=fs, kinematics=kin, quantity=quantity, shaft=shaft, bearing={
        "name": name, "n_balls": n, "ball_diameter_m": d, "pitch_diameter_m": big_d,
        "contact_angle_deg": alpha, "turning": turning})

