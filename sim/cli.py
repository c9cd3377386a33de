"""Command-line simulator of one case: the Hydra app behind ``python -m sim``.

Usage
-----
::

    python -m sim                                        # healthy default case
    python -m sim faults=localized_outer                 # one fault from configs/faults/
    python -m sim 'faults=[localized_outer,distributed_inner]'   # faults compose
    python -m sim faults=localized_outer faults.localized_outer.depth=30e-6 \\
        operating.input_speed_rpm=1200 signal.duration=4 name=outer_30um
    python -m sim bearing=cwru_6205_de signal.channels=[carrier_ias,bearing_accel]
    python -m sim bearing=cwru_6205_de +bearing.clearance=1e-5   # a named bearing, one change
    python -m sim '+faults.extra={kind: localized_inner, planet: 1, width: 1e-3, depth: 1e-5}'
    python -m sim mode=info faults=compound_outer        # frequencies only, no simulation
    python -m sim -m operating.input_speed_rpm=600,800,1000   # Hydra multirun sweep
    python -m sim --cfg job                              # print the composed config

``mode=run`` (the default) simulates the case (:func:`sim.simulate`), writes
its record ``<output_dir>/<name>.h5`` (:func:`sim.record.write_record`) and
its figure ``<output_dir>/<name>.png`` (:func:`sim.figures.record_figure`),
and prints where they are, the characteristic frequencies and the wall
time. ``mode=info`` prints the characteristic frequencies
(:func:`sim.characteristic_frequencies`) and the first natural frequencies
(:func:`sim.modal.natural_frequencies`) of the configuration and writes no
record. ``output_dir`` defaults to Hydra's run directory,
``outputs/sim/<date>/<time>`` under the current directory (change it with
``hydra.run.dir=...`` or ``output_dir=...``); Hydra also keeps the composed
config there, in ``.hydra/``.

Configuration
-------------
The primary config is ``configs/sim.yaml`` of the repository; its groups
``gearbox``, ``operating``, ``signal`` and ``faults`` are plain mappings of the
fields of :mod:`sim.parameters`' dataclasses, in SI units. ``bearing`` names an
entry of :data:`sim.bearings.NAMED_BEARINGS` (``planet_6305``, ``cwru_6205_de``,
``mfpt``); fields given beside the name (``+bearing.clearance=1e-5``) override
that bearing's. The ``faults`` group maps a name to the fields of one
:class:`sim.Fault`; choosing several of its files merges them, and a
fault is added with ``+faults.<name>={...}``. The config directory is found
relative to this file (``<repo>/configs``), so the app runs from any working
directory of an editable install (``pip install -e .``); for any other
install, point Hydra at a copy with ``--config-dir`` / ``-cd``.

Errors
------
A parameter outside its accepted range, a value of the wrong type or an
unknown key is reported on stderr as one line naming the field, with exit
status 2, before anything is simulated or written (in a ``-m`` sweep, this
stops the sweep at that job). Hydra's own composition
errors (overriding a key that does not exist without ``+``, a group option
that has no file) exit with status 1 and Hydra's message.
"""

from __future__ import annotations

import math
import re
import sys
import time
from dataclasses import fields, replace
from pathlib import Path

import numpy as np

from .case import Case
from .kinematics import characteristic_frequencies, required_sampling_rate
from .parameters import (
    FAULT_KINDS,
    Bearing,
    Effects,
    Fault,
    Gearbox,
    Operating,
    ParameterError,
    Signal,
)

CONFIG_NAME = "sim"
GROUPS = ("gearbox", "bearing", "operating", "signal", "faults", "effects")
"""Config groups shared with the dataset generator."""
CASE_KEYS = (*GROUPS, "name")
APP_KEYS = ("mode", "step", "output_dir", "encoder")
MODES = ("run", "info", "compare")
N_MODES = 10
"""Natural frequencies printed by ``mode=info``."""
EXIT_CONFIG = 2
"""Exit status of a configuration error."""
COMPARE_BAND_LOW = 40.0
"""Lower edge of ``mode=compare``'s envelope band [Hz]."""

_SECTIONS = {"gearbox": Gearbox, "bearing": Bearing, "operating": Operating, "signal": Signal,
             "effects": Effects}
_FREQUENCY_ROWS = (
    ("sun", "sun", "sun (input) rotation"),
    ("carrier", "carrier", "carrier (output) rotation"),
    ("planet", "planet", "planet rotation, absolute"),
    ("planet relative", "planet_relative", "planet (outer race) relative to the carrier"),
    ("cage", "cage", "cage relative to the carrier"),
    ("ball spin", "ball_spin", "ball spin relative to the cage"),
    ("BPFO", "bpfo", "ball pass, outer race"),
    ("BPFI", "bpfi", "ball pass, inner race"),
    ("BSF", "bsf", "ball spall strike rate, 2 x ball spin"),
    ("mesh", "mesh", "gear mesh"),
)


class ConfigError(ParameterError):
    """A configuration that cannot become a :class:`sim.Case`; the message names the key."""


def _type_ok(annotation: str, value) -> tuple[bool, str]:
    """Whether a config value suits a dataclass field annotation, and what is accepted."""
    if annotation == "float":
        return (isinstance(value, (int, float)) and not isinstance(value, bool)), "a number"
    if annotation == "int":
        return isinstance(value, int) and not isinstance(value, bool), "an integer"
    if annotation == "bool":
        return isinstance(value, bool), "true or false"
    if annotation == "str":
        return isinstance(value, str), "a string"
    if annotation.startswith("tuple[float"):
        return (isinstance(value, (list, tuple))
                and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                        for v in value)), "a list of numbers"
    if annotation.startswith("tuple"):
        return (isinstance(value, (list, tuple))
                and all(isinstance(v, str) for v in value)), "a list of strings"
    return True, ""


def _check_section(values, cls, prefix: str, names: tuple[str, ...] = ()) -> None:
    """Keys and types of one section; ``names``: string keys accepted beside the fields."""
    if not isinstance(values, dict):
        raise ConfigError(f"{prefix} = {values!r} is invalid: accepted a mapping of the fields "
                          f"of sim.{cls.__name__}")
    known = {f.name: f for f in fields(cls)}
    unknown = sorted(set(values) - set(known) - set(names))
    if unknown:
        raise ConfigError(f"{prefix} has unknown keys {unknown}: accepted "
                          f"{sorted(known) + list(names)}")
    for name, value in values.items():
        if name in names:
            if not isinstance(value, str):
                raise ConfigError(f"{prefix}.{name} = {value!r} is invalid: accepted a string")
            continue
        annotation = known[name].type  # a string under ``from __future__ import annotations``
        if not isinstance(annotation, str):
            annotation = getattr(annotation, "__name__", str(annotation))
        ok, accepted = _type_ok(annotation, value)
        if not ok:
            raise ConfigError(f"{prefix}.{name} = {value!r} is invalid: accepted {accepted}")


def _case_dict(cfg) -> dict:
    """The case part of a config as plain containers, type-checked key by key."""
    from omegaconf import DictConfig, OmegaConf

    if isinstance(cfg, DictConfig):
        data = {key: OmegaConf.to_container(cfg[key], resolve=True)
                if isinstance(cfg[key], DictConfig) else cfg[key]
                for key in CASE_KEYS if key in cfg}
    else:
        data = {key: cfg[key] for key in CASE_KEYS if key in cfg}
    for key, cls in _SECTIONS.items():
        if data.get(key) is not None:
            # A bearing names an entry of sim.bearings.NAMED_BEARINGS beside its fields.
            _check_section(data[key], cls, key, ("name",) if key == "bearing" else ())
    faults = data.get("faults") or {}
    if not isinstance(faults, dict):
        raise ConfigError(f"faults = {faults!r} is invalid: accepted a mapping name -> fault")
    for key, fault in faults.items():
        prefix = f"faults.{key}"
        _check_section(fault, Fault, prefix)
        if "kind" not in fault:
            raise ConfigError(f"{prefix}.kind is missing: accepted one of {FAULT_KINDS}")
    return data


def case_from_config(cfg) -> Case:
    """Build and validate the :class:`sim.Case` of a composed config.

    Parameters
    ----------
    cfg : omegaconf.DictConfig or dict
        A config with the groups ``gearbox``, ``bearing``, ``operating``,
        ``signal`` and ``faults`` (a mapping name -> fault) and a ``name``;
        other keys are ignored here, so a dataset generator's config sharing
        the groups can use it too.

    Returns
    -------
    Case
        Built by :meth:`sim.Case.from_dict`.

    Raises
    ------
    sim.ParameterError
        A value of the wrong type, an unknown key or a value out of range;
        the message names the key (``faults.<name>`` for a fault).
    """
    data = _case_dict(cfg)
    faults = data.get("faults") or {}
    try:
        return Case.from_dict(data)
    except ParameterError as err:
        raise ConfigError(_config_names(str(err), faults)) from err


def _config_names(message: str, faults: dict) -> str:
    """Name a fault in a :mod:`sim.parameters` message by its config key.

    ``fault[localized_outer].depth = ...`` becomes ``faults.<key>.depth = ...``
    when one configured fault has that kind; with several, the keys are
    appended.
    """
    match = re.match(r"fault\[(\w+)\]\.", message)
    kind_match = re.match(r"fault\.kind = '(\w+)'", message)
    kind = match[1] if match else (kind_match[1] if kind_match else None)
    keys = [k for k, v in faults.items() if kind is not None and v.get("kind") == kind]
    if len(keys) == 1:
        prefix = match[0] if match else "fault."
        return f"faults.{keys[0]}." + message[len(prefix):]
    if keys:
        return f"{message} (config {', '.join(f'faults.{k}' for k in keys)})"
    return message


def _check_app_keys(cfg) -> tuple[str, float | None]:
    unknown = sorted(set(cfg) - set(CASE_KEYS) - set(APP_KEYS))
    if unknown:
        raise ConfigError(f"config has unknown top-level keys {unknown}: accepted "
                          f"{sorted(CASE_KEYS + APP_KEYS)}")
    mode = cfg.get("mode", "run")
    if mode not in MODES:
        raise ConfigError(f"mode = {mode!r} is invalid: accepted one of {MODES}")
    step = cfg.get("step")
    if step is not None and not (isinstance(step, (int, float)) and not isinstance(step, bool)
                                 and math.isfinite(step) and step > 0):
        raise ConfigError(f"step = {step!r} is invalid: accepted null or a step > 0 s")
    name = cfg.get("name", "case")
    if not isinstance(name, (str, int)) or str(name) in ("", ".", "..") \
            or Path(str(name)).name != str(name):
        raise ConfigError(f"name = {name!r} is invalid: accepted a file name without directories")
    return mode, (None if step is None else float(step))


def _check_step(step: float | None, case: Case) -> None:
    """The same rule as :func:`sim.simulate`, checked before anything runs."""
    if step is None:
        return
    fs = case.signal.fs
    q = round(1.0 / (fs * step))
    if q < 1 or abs(q * step * fs - 1.0) > 1e-9:
        raise ConfigError(f"step = {step!r} is invalid: accepted 1/(fs q) s for an integer "
                          f"q >= 1 (signal.fs = {fs} Hz)")


def summary(case: Case) -> str:
    """One line naming a case's gearbox, bearing and operating point."""
    g, b, o = case.gearbox, case.bearing, case.operating
    return (f"case {case.name!r}: {g.n_planets} planets, teeth sun/planet/ring "
            f"{g.z_sun}/{g.z_planet}/{g.z_ring}; bearing {b.n_balls} balls of "
            f"{b.ball_diameter * 1e3:.4g} mm on {b.pitch_diameter * 1e3:.4g} mm; "
            f"{o.input_speed_rpm:g} rpm, {o.load_torque:g} N m")


def describe_faults(case: Case) -> list[str]:
    """One line per fault: kind, planet, severity and the line family it excites."""
    freqs = characteristic_frequencies(case.gearbox, case.bearing, case.operating)
    if not case.faults:
        return ["faults: none (healthy)"]
    lines = ["faults:"]
    for fault in case.faults:
        if fault.distributed:
            severity = f"order {fault.order}, amplitude {fault.amplitude * 1e6:.3g} um"
        else:
            severity = (f"width {fault.width * 1e3:.3g} mm, depth {fault.depth * 1e6:.3g} um, "
                        f"at {fault.position_deg:g} deg")
        line = freqs.for_fault(fault.kind)
        side = freqs.modulation(fault.kind)
        family = f"lines at k x {line:.4f} Hz"
        if side:
            family += f" +- {side:.4f} Hz sidebands"
        lines.append(f"  {fault.kind} on planet {fault.planet}: {severity}; {family}")
    return lines


def frequency_table(case: Case) -> list[str]:
    """The characteristic frequencies of a case as aligned text lines [Hz]."""
    freqs = characteristic_frequencies(case.gearbox, case.bearing, case.operating).as_dict()
    lines = ["characteristic frequencies [Hz]:"]
    for label, key, meaning in _FREQUENCY_ROWS:
        lines.append(f"  {label:<16s}{freqs[key]:12.4f}   {meaning}")
    return lines


def print_info(case: Case, file=None) -> None:
    """Print a case's configuration summary, characteristic and natural frequencies.

    Parameters
    ----------
    case : Case
        The configuration.
    file : file-like, optional
        Where to print; standard output by default.
    """
    out = file or sys.stdout
    s = case.signal
    for line in [summary(case)] + describe_faults(case) + frequency_table(case):
        print(line, file=out)
    print(f"signal: fs {s.fs:g} Hz (>= {required_sampling_rate(case):.1f} Hz needed), "
          f"{s.duration:g} s after {s.settle_time:g} s settling, integrator step "
          f"{s.step * 1e6:.4g} us, channels {', '.join(s.channels)}", file=out)
    out.flush()
    from .modal import natural_frequencies  # imported late: the modal analysis is optional

    natural = natural_frequencies(case, n=N_MODES)
    print(f"first {len(natural)} natural frequencies [Hz]:", file=out)
    for i, value in enumerate(natural, 1):
        print(f"  {i:>2d}  {value:12.2f}", file=out)


def ideal_case(case: Case) -> Case:
    """The same case on the seed paper's ideal model: no effect, no unit error."""
    gearbox = replace(case.gearbox, **{name: () for name in (*Gearbox.ERRORS_PER_PLANET,
                                                             *Gearbox.BEARINGS_PER_PLANET)},
                      eccentricity_sun=0.0, eccentricity_sun_phase_deg=0.0,
                      eccentricity_ring=0.0, eccentricity_ring_phase_deg=0.0)
    return replace(case, gearbox=gearbox, effects=Effects())


def compare(case: Case, cfg) -> int:
    """``mode=compare``: the case on the ideal model beside it as configured and measured.

    Simulates the case with every schema-2 effect and unit error off, and as configured
    (e.g. ``effects=realistic gearbox=unit_example``), measures the second through the
    ``encoder`` of the config (:mod:`sim.encoder`; its line errors and jitter drawn from
    ``effects.seed``), and writes ``<output_dir>/<name>_compare.png``
    (:func:`sim.figures.comparison_figure`).
    """
    from .encoder import Encoder, measure
    from .figures import comparison_figure
    from .integrate import SimulationError, simulate

    try:
        encoder = Encoder(**dict(cfg.get("encoder") or {}))
    except (ParameterError, TypeError) as err:
        print(f"sim: invalid configuration: {err}", file=sys.stderr)
        return EXIT_CONFIG
    output_dir = Path(str(cfg.output_dir)).expanduser()
    try:
        ideal = simulate(ideal_case(case)).carrier_ias
        real = simulate(case).carrier_ias
    except SimulationError as err:
        print(f"sim: simulation failed: {err}", file=sys.stderr)
        return 1
    rng = np.random.default_rng(np.random.SeedSequence(case.effects.seed, spawn_key=(99,)))
    measured = measure(real, case.signal.fs, encoder, line_errors=encoder.line_errors(rng),
                       rng=rng).ias
    fs = case.signal.fs
    # The envelope of the band above the slow wander (load, speed control) and below
    # Nyquist: where a spall's impacts ring.
    band = (COMPARE_BAND_LOW, 0.45 * fs)
    figure = comparison_figure(
        [("the ideal model (every schema-2 effect and unit error off)", ideal, fs),
         (f"as configured, measured by a {encoder.lines}-line encoder", measured, fs)],
        case, output_dir / f"{case.name}_compare.png", envelope_band=band)
    print(f"comparison figure: {figure}", flush=True)
    return 0


def run(cfg) -> int:
    """Run the app on a composed config; the body of ``python -m sim``.

    Parameters
    ----------
    cfg : omegaconf.DictConfig
        The composed ``sim`` config (``configs/sim.yaml`` and its groups).

    Returns
    -------
    int
        Exit status: 0 on success, 2 (:data:`EXIT_CONFIG`) for a
        configuration error, reported on stderr as one line before anything
        is simulated or written.
    """
    try:
        mode, step = _check_app_keys(cfg)
        case = case_from_config(cfg)
        _check_step(step, case)
    except (ParameterError, TypeError) as err:
        print(f"sim: invalid configuration: {err}", file=sys.stderr)
        return EXIT_CONFIG
    if mode == "info":
        print_info(case)
        return 0
    if mode == "compare":
        return compare(case, cfg)

    from .figures import record_figure
    from .integrate import SimulationError, simulate
    from .record import write_record

    output_dir = Path(str(cfg.output_dir)).expanduser()
    for line in [summary(case)] + describe_faults(case) + frequency_table(case):
        print(line, flush=True)
    start = time.perf_counter()
    try:
        result = simulate(case, step=step)
    except SimulationError as err:
        print(f"sim: simulation failed: {err}", file=sys.stderr)
        return 1
    wall = time.perf_counter() - start
    output_dir.mkdir(parents=True, exist_ok=True)
    record = write_record(output_dir / f"{case.name}.h5", result)
    figure = record_figure(result, output_dir / f"{case.name}.png")
    sig = case.signal
    print(f"simulated {sig.settle_time:g} s + {sig.duration:g} s at fs {sig.fs:g} Hz "
          f"(step {result.step * 1e6:.4g} us) in {wall:.1f} s wall time")
    print(f"record: {record}")
    print(f"figure: {figure}")
    return 0


def _hydra_main(cfg) -> None:
    code = run(cfg)
    if code:
        sys.exit(code)


def main() -> None:
    """Entry point of ``python -m sim``: Hydra parses ``sys.argv``."""
    from .config_files import run_hydra_app

    run_hydra_app("sim", CONFIG_NAME, _hydra_main)
