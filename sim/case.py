"""The case: everything one simulation needs, validated as a whole.

:class:`Case` gathers the parameters of :mod:`sim.parameters` and checks what only
the whole can tell (a fault on a planet the gearbox has, a spall narrower than its
race, a sampling rate that resolves the case's highest frequency). It sits above the
parameters, the kinematics and the bearing registry, which it calls, so that imports
run one way.
"""

from __future__ import annotations

from dataclasses import MISSING, asdict, dataclass, field, fields, replace

from .bearings import bearing_fields
from .kinematics import required_sampling_rate
from .parameters import (
    Bearing,
    Effects,
    Fault,
    Gearbox,
    Operating,
    ParameterError,
    Signal,
    _require,
)


@dataclass(frozen=True)
class Case:
    """Everything one simulation needs: gearbox, bearing, operating point, faults, signal."""

    gearbox: Gearbox = field(default_factory=Gearbox)
    bearing: Bearing = field(default_factory=Bearing)
    operating: Operating = field(default_factory=Operating)
    faults: tuple[Fault, ...] = ()
    signal: Signal = field(default_factory=Signal)
    name: str = "case"
    effects: Effects = field(default_factory=Effects)

    def __post_init__(self) -> None:
        object.__setattr__(self, "faults", tuple(self.faults))
        for fault in self.faults:
            _require(fault.planet < self.gearbox.n_planets, f"fault[{fault.kind}].planet",
                     fault.planet, f"0 <= planet < n_planets = {self.gearbox.n_planets}")
            if not fault.distributed:
                race = {"inner": self.bearing.inner_race_radius,
                        "outer": self.bearing.outer_race_radius,
                        "ball": 0.5 * self.bearing.ball_diameter}[fault.part]
                _require(fault.width < race, f"fault[{fault.kind}].width", fault.width,
                         f"below the radius of the faulty surface {race:.4g} m")
        needed = required_sampling_rate(self)
        _require(self.signal.fs >= needed, "signal.fs", self.signal.fs,
                 f">= {needed:.1f} Hz, the minimum sampling rate of this case (2.56 x its "
                 "highest characteristic frequency to be resolved, see "
                 "sim.kinematics.required_sampling_rate)")
        # The random effects are tabulated at the output rate (sim.effects): their bands
        # must sit well below its Nyquist frequency.
        for name in ("slip_bandwidth", "load_fluctuation_bandwidth", "speed_noise_bandwidth",
                     "load_periodic_frequency"):
            value = getattr(self.effects, name)
            _require(value <= self.signal.fs / 8, f"effects.{name}", value,
                     f"<= fs / 8 = {self.signal.fs / 8:g} Hz")

    def with_faults(self, *faults: Fault, name: str | None = None) -> Case:
        """The same case with other faults."""
        return replace(self, faults=tuple(faults), name=name or self.name)

    def to_dict(self) -> dict:
        """Plain nested dict of every parameter (for HDF5 attributes and YAML)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> Case:
        """Build (and validate) a case from a nested dict such as a Hydra config.

        The ``bearing`` mapping may name a bearing of :data:`sim.bearings.NAMED_BEARINGS`
        (``name``); its other keys then override that bearing's fields
        (:func:`sim.bearings.bearing_fields`).
        """
        data = dict(data)
        unknown = set(data) - {f.name for f in fields(cls)}
        if unknown:
            raise ParameterError(f"case has unknown fields {sorted(unknown)}: accepted "
                                 f"{[f.name for f in fields(cls)]}")
        kwargs = {}
        for key, kind in (("gearbox", Gearbox), ("bearing", Bearing),
                          ("operating", Operating), ("signal", Signal), ("effects", Effects)):
            if key in data and data[key] is not None:
                values = bearing_fields(data[key]) if key == "bearing" else data[key]
                kwargs[key] = _build(kind, values, key)
        faults = data.get("faults") or ()
        if isinstance(faults, dict):  # Hydra groups compose faults as a mapping name -> fault
            faults = list(faults.values())
        kwargs["faults"] = tuple(_build(Fault, f, "fault") for f in faults)
        if "name" in data:
            kwargs["name"] = str(data["name"])
        return cls(**kwargs)


def _build(kind, values, prefix: str):
    values = dict(values)
    allowed = {f.name for f in fields(kind)}
    unknown = set(values) - allowed
    if unknown:
        raise ParameterError(f"{prefix} has unknown fields {sorted(unknown)}: accepted "
                             f"{sorted(allowed)}")
    if "channels" in values:
        values["channels"] = tuple(values["channels"])
    for name in getattr(kind, "ERRORS_PER_PLANET", ()):
        if name in values:
            values[name] = tuple(float(v) for v in values[name])
    missing = [f.name for f in fields(kind) if f.name not in values
               and f.default is MISSING and f.default_factory is MISSING]
    if missing:
        raise ParameterError(f"{prefix} lacks {missing}: accepted a mapping that gives every "
                             f"required field of {kind.__name__}")
    for f in fields(kind):
        # YAML gives 1e-3 as a float but 10 as an int; accept ints where floats are expected.
        if f.name in values and f.type == "float" and isinstance(values[f.name], int) \
                and not isinstance(values[f.name], bool):
            values[f.name] = float(values[f.name])
    return kind(**values)
