"""Schemas of the generator's configuration: dataclasses that validate types and ranges.

Hydra composes ``configs/generate.yaml`` from its groups; :func:`load_config`
merges the result into these dataclasses (OmegaConf checks the types, each
``__post_init__`` the ranges) and builds one :class:`sim.Case` per group so
that every physical parameter is validated by :mod:`sim.parameters` before
any simulation starts. Errors name the field and the accepted range.
"""

from __future__ import annotations

import itertools
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

import sim
from sim import FAULT_KINDS, ParameterError
from sim.bearings import bearing_fields

from .added_fields import ADDED_AT_THEIR_OLD_VALUE as ADDED_AT_THEIR_OLD_VALUE  # offered here
from .added_fields import ADDED_TOLERANCES, without_added_fields
from .encoder_config import build_encoder, in_dataset
from .encoder_config import encoder_of as encoder_of  # offered here too
from .presets import PAPER_CASES
from .tolerance_grades import CUSTOM, GRADES
from .units import extreme_units


def _require(condition: bool, name: str, value, accepted: str) -> None:
    if not condition:
        raise ParameterError(f"{name} = {value!r} is invalid: accepted {accepted}")


def _range(name: str, values, *, positive: bool = False, integer: bool = False) -> None:
    _require(len(values) == 2, name, list(values), "[low, high]")
    lo, hi = values
    _require(all(math.isfinite(v) for v in values), name, list(values), "finite numbers")
    _require(lo <= hi, name, list(values), "low <= high (an empty or inverted range is not)")
    if positive:
        _require(lo > 0, name, list(values), "values > 0")
    else:
        _require(lo >= 0, name, list(values), "values >= 0")
    if integer:
        _require(all(float(v).is_integer() for v in values), name, list(values), "integers")


@dataclass
class SeveritySpace:
    """Ranges severities are drawn from, uniformly (SI units; orders are integers)."""

    waviness_order: list[int] = field(default_factory=lambda: [6, 12])
    waviness_amplitude: list[float] = field(default_factory=lambda: [0.5e-6, 3e-6])
    """[m]"""
    spall_width: list[float] = field(default_factory=lambda: [0.5e-3, 2e-3])
    """[m]"""
    spall_depth: list[float] = field(default_factory=lambda: [10e-6, 40e-6])
    """[m]"""
    spall_position_deg: list[float] = field(default_factory=lambda: [-30.0, 30.0])
    """Race spalls from the load-zone centre; ball spalls on the ball [deg]."""
    spall_edge_fraction: float = 0.2

    def __post_init__(self) -> None:
        p = "dataset.severity"
        _range(f"{p}.waviness_order", self.waviness_order, positive=True, integer=True)
        _range(f"{p}.waviness_amplitude", self.waviness_amplitude, positive=True)
        _require(self.waviness_amplitude[1] <= 1e-4, f"{p}.waviness_amplitude",
                 list(self.waviness_amplitude), "values <= 1e-4 m")
        _range(f"{p}.spall_width", self.spall_width, positive=True)
        _range(f"{p}.spall_depth", self.spall_depth, positive=True)
        lo, hi = self.spall_position_deg
        _require(math.isfinite(lo) and math.isfinite(hi) and lo <= hi,
                 f"{p}.spall_position_deg", list(self.spall_position_deg),
                 "[low, high], low <= high")
        _require(0 <= self.spall_edge_fraction <= 0.5, f"{p}.spall_edge_fraction",
                 self.spall_edge_fraction, "0 <= fraction <= 0.5")


@dataclass
class FaultSpace:
    """Which compound-fault combinations records draw from.

    A record first draws its number of faults n with probabilities
    proportional to ``n_faults_weights[n]`` (n = 0 is healthy), then n
    distinct kinds from ``kinds`` with probabilities proportional to
    ``kind_weights``, each on a planet drawn from ``planets`` (or all on one
    planet's bearing when ``same_bearing``). ``exclude`` lists pairs of kinds
    never drawn together: a draw holding one is drawn again from the same
    stream (none listed, the default, draws as before). With ``presets`` set, a
    record instead draws one named preset (:data:`datasets.presets.PAPER_CASES`,
    or ``healthy``), all its kinds on one planet's bearing.
    """

    kinds: list[str] = field(default_factory=lambda: list(FAULT_KINDS))
    n_faults_weights: list[float] = field(default_factory=lambda: [1.0, 2.0, 2.0, 1.0])
    kind_weights: list[float] | None = None
    planets: list[int] | None = None
    same_bearing: bool = False
    presets: list[str] = field(default_factory=list)
    exclude: list[list[str]] = field(default_factory=list)

    def __post_init__(self) -> None:
        p = "dataset.faults"
        _require(len(self.kinds) > 0, f"{p}.kinds", list(self.kinds), "at least one kind")
        for kind in self.kinds:
            _require(kind in FAULT_KINDS, f"{p}.kinds", kind, f"any of {FAULT_KINDS}")
        _require(len(set(self.kinds)) == len(self.kinds), f"{p}.kinds", list(self.kinds),
                 "distinct kinds")
        w = list(self.n_faults_weights)
        _require(len(w) >= 1 and all(math.isfinite(x) and x >= 0 for x in w) and sum(w) > 0,
                 f"{p}.n_faults_weights", w, "weights >= 0, not all zero")
        _require(len(w) - 1 <= len(self.kinds), f"{p}.n_faults_weights", w,
                 f"at most {len(self.kinds) + 1} entries (0 to {len(self.kinds)} faults)")
        if self.kind_weights is not None:
            kw = list(self.kind_weights)
            _require(len(kw) == len(self.kinds) and all(math.isfinite(x) and x > 0 for x in kw),
                     f"{p}.kind_weights", kw, f"{len(self.kinds)} weights > 0, one per kind")
        if self.planets is not None:
            _require(len(self.planets) > 0 and all(int(x) >= 0 for x in self.planets),
                     f"{p}.planets", list(self.planets), "planet indices >= 0")
        for name in self.presets:
            _require(name in PAPER_CASES or name == "healthy", f"{p}.presets", name,
                     f"any of {['healthy', *PAPER_CASES]}")
        for pair in self.exclude:
            two = len(pair) == 2 and pair[0] != pair[1]
            _require(two and all(k in self.kinds for k in pair), f"{p}.exclude", list(pair),
                     f"pairs of two distinct kinds of {list(self.kinds)}")
        if self.exclude:
            largest = self.largest_allowed()
            _require(all(x == 0 for x in w[largest + 1:]), f"{p}.n_faults_weights", w,
                     f"weight 0 beyond {largest} faults: with exclude = "
                     f"{[list(q) for q in self.exclude]} no record holds more")

    def allowed(self, kinds) -> bool:
        """Whether a set of kinds holds no pair of ``exclude``."""
        return not any(a in kinds and b in kinds for a, b in self.exclude)

    def largest_allowed(self) -> int:
        """The most kinds one record can hold without an excluded pair."""
        return max(len(c) for n in range(len(self.kinds) + 1)
                   for c in itertools.combinations(self.kinds, n) if self.allowed(c))


@dataclass
class OperatingSpace:
    """Ranges of the operating condition, drawn uniformly per record.

    ``levels = 0`` draws continuous values; ``levels = n`` draws from n evenly
    spaced values per range, so that conditions repeat and each healthy
    reference simulation serves every record at its condition.
    """

    input_speed_rpm: list[float] = field(default_factory=lambda: [600.0, 1200.0])
    load_torque: list[float] = field(default_factory=lambda: [20.0, 100.0])
    """[N m]"""
    levels: int = 0

    def __post_init__(self) -> None:
        _range("operating.input_speed_rpm", self.input_speed_rpm, positive=True)
        _range("operating.load_torque", self.load_torque)
        _require(self.levels >= 0, "operating.levels", self.levels, "an integer >= 0")
        for rpm in self.input_speed_rpm:
            sim.Operating(input_speed_rpm=float(rpm))  # its own range check
        for torque in self.load_torque:
            sim.Operating(load_torque=float(torque))

    def grid(self, values) -> list[float]:
        lo, hi = values
        if self.levels <= 1 or lo == hi:
            return [0.5 * (lo + hi)] if self.levels == 1 else [lo, hi]
        return [lo + (hi - lo) * i / (self.levels - 1) for i in range(self.levels)]


@dataclass
class ToleranceSpace:
    """The unit-to-unit variation each unit is drawn from (datasets/units.py).

    Relative spreads (dimensionless, 0 <= spread < 1): each parameter of the group is
    drawn independently, uniformly within +-spread about its nominal value (the
    ``gearbox`` and ``bearing`` configs), ``nominal * (1 + spread * U(-1, 1))``.
    Absolute magnitudes [m] (0 <= value <= 1e-4): each planet pin's radial and
    tangential position error is the nominal one plus ``U(-value, value)``; each
    eccentricity (the sun's, each planet's, the ring's) adds to the nominal one a vector
    of magnitude ``U(0, value)`` at a phase ``U(0, 360)`` deg. Every field at 0 gives
    the nominal gearbox exactly. Which parameters each group holds:
    :data:`datasets.units.RELATIVE` and :data:`datasets.units.RELATIVE_ADDED`.

    ``grade`` names a manufacturing grade (:data:`datasets.tolerance_grades.GRADES`): one
    other than ``custom`` gives the pin errors, the eccentricities and the clearance
    (replacing ``pin_error_*``, ``eccentricity_*``, ``clearance`` and, under a clearance
    group, ``planet_clearance``); the other spreads stay the fields'.
    """

    grade: str = "custom"
    """custom (the fields give every value, as schema 2.0), schema2_0, iso_fine or
    iso_standard (docs/MODEL.md, "Manufacturing tolerance grades")."""
    mesh_stiffness: float = 0.0
    """Sun and ring mean mesh stiffnesses."""
    support_stiffness: float = 0.0
    """Sun, ring and carrier radial supports and the ring's torsional support."""
    contact_stiffness: float = 0.0
    """The planet bearings' Hertzian contact stiffness K."""
    damping_ratio: float = 0.0
    """Mesh, support, shaft, fit and resonator damping ratios."""
    clearance: float = 0.0
    """The planet bearings' radial clearance."""
    mass: float = 0.0
    """Sun, planet, ring, carrier and race masses."""
    inertia: float = 0.0
    """Sun, planet, ring and carrier moments of inertia."""
    pin_error_radial: float = 0.0
    """[m]"""
    pin_error_tangential: float = 0.0
    """[m]"""
    eccentricity_sun: float = 0.0
    """[m]"""
    eccentricity_planet: float = 0.0
    """[m], each planet's own."""
    eccentricity_ring: float = 0.0
    """[m]"""
    shaft_stiffness: float = 0.0
    """The motor coupling's and the output shaft's torsional stiffnesses."""
    speed_loop: float = 0.0
    """The speed loop's bandwidth (its PI gains follow from it)."""
    planet_clearance: float = 0.0
    """Each planet bearing's own clearance about the unit's (``gearbox.bearing_clearances``)."""
    planet_contact_stiffness: float = 0.0
    """Each planet bearing's own Hertzian K about the unit's
    (``gearbox.bearing_contact_stiffnesses``)."""

    RELATIVE_FIELDS = ("mesh_stiffness", "support_stiffness", "contact_stiffness",
                       "damping_ratio", "clearance", "mass", "inertia")
    ABSOLUTE_FIELDS = ("pin_error_radial", "pin_error_tangential", "eccentricity_sun",
                       "eccentricity_planet", "eccentricity_ring")
    ADDED_FIELDS = ADDED_TOLERANCES
    """Relative spreads added after schema 2.0 (drawn after its draws; 0 in its configs)."""
    ABSOLUTE_LIMIT = 1e-4
    """Largest absolute tolerance [m]."""

    def __post_init__(self) -> None:
        p = "dataset.tolerances"
        _require(isinstance(self.grade, str) and self.grade in GRADES, f"{p}.grade",
                 self.grade, f"one of {', '.join(GRADES)}")
        for name in (*self.RELATIVE_FIELDS, *self.ADDED_FIELDS):
            value = getattr(self, name)
            _require(math.isfinite(value) and 0 <= value < 1, f"{p}.{name}", value,
                     "a relative spread 0 <= spread < 1")
        for name in self.ABSOLUTE_FIELDS:
            value = getattr(self, name)
            _require(math.isfinite(value) and 0 <= value <= self.ABSOLUTE_LIMIT,
                     f"{p}.{name}", value, f"0 <= m <= {self.ABSOLUTE_LIMIT:g}")

    @property
    def any(self) -> bool:
        """Whether any tolerance is non-zero (a named grade's are)."""
        return self.grade != CUSTOM or any(
            getattr(self, n) for n in (*self.RELATIVE_FIELDS, *self.ABSOLUTE_FIELDS,
                                       *self.ADDED_FIELDS))


@dataclass
class DatasetConfig:
    """What to generate and where."""

    name: str = "dataset"
    n_records: int = 1000
    seed: int = 0
    output: str = "data/dataset.h5"
    """HDF5 file to write; its work files live in ``<output>.parts/`` until it is complete."""
    overwrite: bool = False
    """Replace an output made with another config (otherwise such a rerun refuses)."""
    contributions: bool = True
    """Simulate each fault alone and the healthy gearbox for the contribution labels."""
    coherence_nperseg: int = 1024
    coherence_band: list[float] = field(default_factory=lambda: [0.0, 1000.0])
    """Band [Hz] the coherence is averaged over (see sim.analysis.fault_contributions)."""
    max_retries: int = 2
    reuse: list[str] = field(default_factory=list)
    """Finished dataset files whose records are copied instead of simulated: made by a
    config that differs from this one at most in ``n_records`` (and name, output), so
    that their record i is this config's record i (each is drawn from (seed, i))."""
    faults: FaultSpace = field(default_factory=FaultSpace)
    severity: SeveritySpace = field(default_factory=SeveritySpace)
    units: int = 0
    """Distinct units (gearboxes drawn from ``tolerances``): each record draws one uniformly
    from a stream of its own (datasets/units.py); 0 = no unit variation, every record the
    nominal gearbox (the schema-1 records)."""
    tolerances: ToleranceSpace = field(default_factory=ToleranceSpace)
    reference: bool = True
    """Simulate and store each record's healthy reference (``references``): its unit's
    healthy gearbox at its condition, with randomness of its own."""
    encoder: Any = None
    """The measurement chain, the fields of ``sim.encoder.Encoder`` (null: none, the loader
    serves the true IAS). The file stores the true IAS; the loader measures it."""

    def __post_init__(self) -> None:
        p = "dataset"
        _require(self.n_records >= 1, f"{p}.n_records", self.n_records, "an integer >= 1")
        _require(self.units >= 0, f"{p}.units", self.units,
                 "an integer >= 0 (0: no unit variation)")
        _require(self.encoder is None or isinstance(self.encoder, dict), f"{p}.encoder",
                 self.encoder, "null or a mapping of the fields of sim.encoder.Encoder")
        _require(0 <= self.seed < 2 ** 63, f"{p}.seed", self.seed, "0 <= seed < 2^63")
        _require(self.coherence_nperseg >= 16, f"{p}.coherence_nperseg",
                 self.coherence_nperseg, "an integer >= 16")
        _range(f"{p}.coherence_band", self.coherence_band)
        _require(self.coherence_band[1] > self.coherence_band[0], f"{p}.coherence_band",
                 list(self.coherence_band), "low < high")
        _require(0 <= self.max_retries <= 10, f"{p}.max_retries", self.max_retries,
                 "0 <= retries <= 10")
        _require(bool(self.output) and not self.output.endswith("/"), f"{p}.output",
                 self.output, "a file path")


@dataclass
class ExecutorConfig:
    """Where the records are simulated.

    ``kind``: ``serial`` (this process), ``local`` (a process pool over
    ``workers`` cores, 0 = all), ``dask`` (a Dask cluster: the scheduler at
    ``address``, or a LocalCluster of ``workers`` processes when it is null).
    """

    kind: str = "local"
    workers: int = 0
    address: str | None = None
    progress: bool = True
    batch: int = 8
    """Records per task: their runs are integrated together (sim.batch), which does not
    change the records; 0: every run alone (the single-record kernel), a record a task."""

    def __post_init__(self) -> None:
        _require(self.kind in ("serial", "local", "dask"), "executor.kind", self.kind,
                 "serial, local or dask")
        _require(self.workers >= 0, "executor.workers", self.workers, "an integer >= 0")
        _require(isinstance(self.batch, int) and 0 <= self.batch <= 256, "executor.batch",
                 self.batch, "an integer 0 <= records <= 256 (0: no batching)")

    @property
    def n_workers(self) -> int:
        if self.kind == "serial":
            return 1
        return self.workers or len(os.sched_getaffinity(0))


@dataclass
class GenerateSchema:
    """The whole generator config (the typed part; physics groups are plain mappings)."""

    gearbox: Any = field(default_factory=dict)
    bearing: Any = field(default_factory=dict)
    signal: Any = field(default_factory=dict)
    effects: Any = field(default_factory=dict)
    operating: OperatingSpace = field(default_factory=OperatingSpace)
    dataset: DatasetConfig = field(default_factory=DatasetConfig)
    executor: ExecutorConfig = field(default_factory=ExecutorConfig)


SECTIONS = ("gearbox", "bearing", "signal", "effects", "operating", "dataset", "executor")
"""The sections of a generator config."""


@dataclass(frozen=True)
class GenerateConfig:
    """A validated generator config: typed sections and the sim parameter groups."""

    dataset: DatasetConfig
    operating: OperatingSpace
    executor: ExecutorConfig
    physics: dict
    """``gearbox``, ``bearing``, ``signal`` and ``effects`` mappings for
    :meth:`sim.Case.from_dict` (``effects.seed`` is 0: each record sets its own)."""
    resolved: dict
    """The whole resolved config as plain containers, the bearing's fields written out
    (:func:`resolve_bearing`; stored with the output)."""

    def base_case(self) -> sim.Case:
        """The healthy case at the centre of the operating ranges."""
        return sim.Case.from_dict({**self.physics, "operating": {
            "input_speed_rpm": float(sum(self.operating.input_speed_rpm) / 2),
            "load_torque": float(sum(self.operating.load_torque) / 2)}})

    def fingerprint(self, ignore: tuple[str, ...] = ()) -> str:
        """Hash of everything that determines the records (not where or how they run).

        ``ignore``: ``dataset`` fields left out as well (``("n_records",)``: the
        hash that two configs share when their record i is the same record).
        """
        return fingerprint_of(self.resolved, ignore)


def fingerprint_of(resolved: dict, ignore: tuple[str, ...] = ()) -> str:
    """:meth:`GenerateConfig.fingerprint` of a resolved config (as a dataset file stores it)."""
    import hashlib
    import json

    content = {k: v for k, v in resolved.items() if k != "executor"}
    # The bearing's fields decide the records; its registry name only labels them (and
    # configs stored before the registry have none).
    content["bearing"] = {k: v for k, v in (content.get("bearing") or {}).items()
                          if k != "name"}
    content["dataset"] = {k: v for k, v in content["dataset"].items()
                          if k not in ("output", "overwrite", "name", "reuse", *ignore)}
    # A field added later, at the value that gives the records made before it, hashes as
    # its absence: a file made before the field existed keeps its fingerprint.
    content = without_added_fields(content)
    return hashlib.sha256(json.dumps(content, sort_keys=True, default=str)
                          .encode()).hexdigest()[:16]


def _scalars_to_ranges(container: dict) -> dict:
    op = dict(container.get("operating") or {})
    for key in ("input_speed_rpm", "load_torque"):
        if key in op and not isinstance(op[key], (list, tuple)):
            op[key] = [op[key], op[key]]
    container["operating"] = op
    return container


def resolve_bearing(values) -> dict:
    """The bearing section with every field of :class:`sim.Bearing` written out.

    ``name`` (an entry of :data:`sim.bearings.NAMED_BEARINGS`) is kept as given,
    and the named bearing's fields, overridden by the keys given beside it
    (:func:`sim.bearings.bearing_fields`), are added, so that the config a
    dataset stores holds the parameters its records were made with, whatever
    the registry later says.
    """
    _require(isinstance(values, dict) or values is None, "bearing", values,
             "a mapping: name (of sim.bearings.NAMED_BEARINGS) and fields of sim.Bearing")
    values = dict(values or {})
    name = {"name": values["name"]} if "name" in values else {}
    return {**name, **bearing_fields(values)}


def load_config(cfg) -> GenerateConfig:
    """Validate a composed config (DictConfig or dict) before anything runs.

    Raises
    ------
    sim.ParameterError
        Naming the field and the accepted range, for a bad type, value,
        range, kind, output path, or a sampling rate too low for the
        requested fault kinds at the highest requested speed.
    """
    container = OmegaConf.to_container(cfg, resolve=True) if isinstance(cfg, DictConfig) \
        else dict(cfg)
    container = {k: v for k, v in container.items() if k != "hydra"}
    container = _scalars_to_ranges(container)
    container["bearing"] = resolve_bearing(container.get("bearing"))
    unknown = set(container) - set(SECTIONS)
    if unknown:
        raise ParameterError(f"config has unknown sections {sorted(unknown)}: accepted "
                             f"{', '.join(SECTIONS)}")
    try:
        typed = OmegaConf.merge(OmegaConf.structured(GenerateSchema), container)
        obj = OmegaConf.to_object(typed)
    except OmegaConfBaseException as err:
        key = getattr(err, "full_key", None) or "config"
        raise ParameterError(f"{key} is invalid: {err.msg if hasattr(err, 'msg') else err}"
                             ) from None
    physics = {k: dict(container.get(k) or {}) for k in ("gearbox", "bearing", "signal",
                                                         "effects")}
    config = GenerateConfig(dataset=obj.dataset, operating=obj.operating,
                            executor=obj.executor, physics=physics, resolved=container)
    _check_physics(config)
    _check_output(config.dataset.output)
    return config


def kinds_drawn(space: FaultSpace) -> list[str]:
    """The fault kinds records of a fault space can hold."""
    if not space.presets:
        return list(space.kinds)
    return sorted({k for name in space.presets if name != "healthy" for k in PAPER_CASES[name]})


def _check_physics(config: GenerateConfig) -> None:
    seed = config.physics["effects"].get("seed", 0)
    _require(seed == 0, "effects.seed", seed,
             "0: the generator draws each record's effects seed from dataset.seed "
             "(change that for other realisations)")
    base = config.base_case()  # gearbox, bearing, signal, effects validated here
    n_planets = base.gearbox.n_planets
    space = config.dataset.faults
    if "distributed_ball" in kinds_drawn(space):
        lo, hi = (int(v) for v in config.dataset.severity.waviness_order)
        _require(hi // 2 >= (lo + 1) // 2, "dataset.severity.waviness_order", [lo, hi],
                 "a range holding an even order (ball waviness of odd order excites "
                 "nothing, so balls draw even orders)")
    for planet in space.planets or []:
        _require(planet < n_planets, "dataset.faults.planets", planet,
                 f"0 <= planet < n_planets = {n_planets}")
    # The sampling rate must hold every requested kind at the fastest condition.
    sev = config.dataset.severity
    faults = []
    for kind in kinds_drawn(space):
        if kind.startswith("distributed"):
            faults.append(sim.Fault(kind, order=int(sev.waviness_order[1]),
                                    amplitude=float(sev.waviness_amplitude[1])))
        else:
            faults.append(sim.Fault(kind, width=float(sev.spall_width[1]),
                                    depth=float(sev.spall_depth[1])))
    fast = sim.Operating(input_speed_rpm=float(max(config.operating.input_speed_rpm)),
                         load_torque=float(max(config.operating.load_torque)))
    try:
        sim.Case(gearbox=base.gearbox, bearing=base.bearing, operating=fast,
                 signal=base.signal, faults=tuple(faults))
    except ParameterError as err:
        raise ParameterError(f"{err} (for the requested fault kinds at "
                             f"{fast.input_speed_rpm:g} rpm, the top of operating.input_speed_rpm)"
                             ) from None
    _check_units(config, base)
    _check_encoder(config, base, fast)
    n_samples = round(base.signal.duration * base.signal.fs)
    _require(config.dataset.coherence_nperseg <= n_samples, "dataset.coherence_nperseg",
             config.dataset.coherence_nperseg, f"<= the record length, {n_samples} samples")


def _check_units(config: GenerateConfig, base: sim.Case) -> None:
    """The extreme units the tolerances allow are valid gearboxes and bearings."""
    if not config.dataset.units:
        return
    for gearbox, bearing, which in extreme_units(config, base.gearbox, base.bearing):
        try:
            sim.Case(gearbox=gearbox, bearing=bearing, operating=base.operating,
                     signal=base.signal, effects=base.effects)
        except ParameterError as err:
            raise ParameterError(f"{err} (the {which} unit dataset.tolerances allows about "
                                 "the nominal gearbox and bearing)") from None


def _check_encoder(config: GenerateConfig, base: sim.Case, fast: sim.Operating) -> None:
    """The encoder's fields, and its clock against its pulse rate at the fastest speed."""
    values = config.dataset.encoder
    if values is None:
        return
    encoder = build_encoder(values)
    carrier_hz = sim.characteristic_frequencies(base.gearbox, base.bearing, fast).carrier
    try:
        encoder.check_rate(carrier_hz)
    except ParameterError as err:
        raise ParameterError(f"{in_dataset(str(err))} (the carrier at "
                             f"{fast.input_speed_rpm:g} rpm, the top of "
                             "operating.input_speed_rpm)") from None


def _check_output(output: str) -> None:
    path = Path(output)
    parent = path.parent if str(path.parent) else Path(".")
    probe = parent
    while not probe.exists():  # the first existing ancestor must let us create the rest
        probe = probe.parent
    _require(probe.is_dir() and os.access(probe, os.W_OK | os.X_OK), "dataset.output", output,
             f"a path whose directory can be written ({probe} cannot)")
    _require(not path.is_dir(), "dataset.output", output, "a file path, not a directory")
