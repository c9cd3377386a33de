"""Units: the gearboxes a dataset's records are made on, each drawn once from tolerances.

A dataset of ``dataset.units = U > 0`` has U units, numbered 0 to U - 1. Unit u is
a pure function of ``(dataset.seed, u)`` and the config (the nominal ``gearbox`` and
``bearing``, ``dataset.tolerances``): its parameters come from a stream of its own,

    numpy.random.default_rng(numpy.random.SeedSequence([seed, UNIT_SALT], spawn_key=(u,)))

a root distinct from the records' ``SeedSequence(seed, spawn_key=(i, ...))``, so a unit
is the same gearbox in every record that has it, on any worker. Its encoder's line
errors come from another, ``SeedSequence([seed, ENCODER_SALT], spawn_key=(u + 1,))``
(key 0 is the encoder of the nominal gearbox, ``units = 0``), and the angle its disc is
mounted at from ``SeedSequence([seed, ENCODER_SALT], spawn_key=(u + 1, 1))``.

From its stream a unit draws, always in this order and always every value (a zero
tolerance multiplies its draw by 0), so that changing one tolerance leaves every other
parameter's draw alone:

1. one ``U(-1, 1)`` per parameter of :data:`RELATIVE`, in its order: the parameter is
   ``nominal * (1 + spread * U)``;
2. ``n_planets`` radial pin position errors, then ``n_planets`` tangential ones, each
   ``nominal + value * U(-1, 1)`` [m] (planet by planet);
3. ``n_planets + 2`` eccentricity magnitudes ``value * U(0, 1)`` [m] (the sun, each
   planet, the ring), then as many phases ``U(0, 360)`` deg; each is added as a vector
   to the nominal eccentricity.

Schema 2.0's units draw these three and no more. The draws added since come after them,
so that a config whose added spreads are 0 (and whose grade is ``custom``) draws schema
2.0's units bit for bit:

4. one ``U(-1, 1)`` per parameter of :data:`RELATIVE_ADDED`, in its order, applied as in 1;
5. ``n_planets`` ``U(-1, 1)``, one per planet bearing's own clearance
   (``gearbox.bearing_clearances``): the unit's ``bearing.clearance`` times
   ``1 + planet_clearance * U``, or, under a grade's clearance group [c_min, c_max],
   ``c_min + (c_max - c_min) (1 + U) / 2`` (uniform over the group);
6. ``n_planets`` ``U(-1, 1)``, one per planet bearing's own Hertzian K
   (``gearbox.bearing_contact_stiffnesses``): the unit's ``bearing.contact_stiffness``
   times ``1 + planet_contact_stiffness * U``.

A named ``dataset.tolerances.grade`` (:mod:`datasets.tolerance_grades`) changes what the
draws are scaled by, not what is drawn: it gives the pin errors' and eccentricities'
magnitudes and the clearance, in place of those fields.

A parameter whose tolerance is 0 keeps its nominal value exactly (an empty list of
pin errors, planet eccentricities or per-planet bearing values stays empty).
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import replace

import numpy as np

import sim

from .added_fields import without_added_fields
from .encoder_config import encoder_of
from .tolerance_grades import grade_values

UNIT_SALT = 0x756E_6974
"""Second word of the units' root seed (``b"unit"``)."""
ENCODER_SALT = 0x656E_636F
"""Second word of the encoders' root seed (``b"enco"``)."""
NO_UNIT = -1
"""``records/unit`` of a record made on the nominal gearbox (``dataset.units = 0``)."""

RELATIVE = {
    "mesh_stiffness": (("gearbox", "mesh_stiffness_sun"), ("gearbox", "mesh_stiffness_ring")),
    "support_stiffness": (("gearbox", "support_stiffness_sun"),
                          ("gearbox", "support_stiffness_ring"),
                          ("gearbox", "support_stiffness_carrier"),
                          ("gearbox", "torsional_stiffness_ring")),
    "contact_stiffness": (("bearing", "contact_stiffness"),),
    "damping_ratio": (("gearbox", "mesh_damping_ratio"), ("gearbox", "support_damping_ratio"),
                      ("gearbox", "shaft_damping_ratio"), ("bearing", "fit_damping_ratio"),
                      ("bearing", "resonance_damping_ratio")),
    "clearance": (("bearing", "clearance"),),
    "mass": (("gearbox", "mass_sun"), ("gearbox", "mass_planet"), ("gearbox", "mass_ring"),
             ("gearbox", "mass_carrier"), ("bearing", "mass_inner_race"),
             ("bearing", "mass_outer_race")),
    "inertia": (("gearbox", "inertia_sun"), ("gearbox", "inertia_planet"),
                ("gearbox", "inertia_ring"), ("gearbox", "inertia_carrier")),
}
"""Each relative tolerance of :class:`datasets.schema.ToleranceSpace` of schema 2.0 and the
parameters (section, field) it spreads, each drawn independently. The model has one value
of each for the whole gearbox (every planet and every planet bearing share it, unless
``planet_clearance``, ``planet_contact_stiffness`` or a grade's clearance group give each
planet bearing its own). Not varied: the geometry (teeth, module, diameters, balls), the
rig's motor and load inertias, the speed loop's damping, the pin and fit stiffnesses,
the race damping and the resonator's mass and frequency."""

RELATIVE_ADDED = {
    "shaft_stiffness": (("gearbox", "coupling_stiffness"), ("gearbox", "output_shaft_stiffness")),
    "speed_loop": (("gearbox", "speed_control_bandwidth"),),
}
"""The relative tolerances added after schema 2.0 and the parameters they spread: drawn
after every draw of schema 2.0 (step 4 of the module's order)."""


def unit_generator(seed: int, unit: int) -> np.random.Generator:
    """The random stream of unit ``unit``'s parameters."""
    return np.random.default_rng(np.random.SeedSequence([seed, UNIT_SALT], spawn_key=(unit,)))


def encoder_generator(seed: int, unit: int) -> np.random.Generator:
    """The random stream of the line errors of unit ``unit``'s encoder (``NO_UNIT``:
    the nominal gearbox's)."""
    return np.random.default_rng(np.random.SeedSequence([seed, ENCODER_SALT],
                                                        spawn_key=(unit + 1,)))


def _add_eccentricity(nominal: float, phase_deg: float, magnitude: float, angle_deg: float
                      ) -> tuple[float, float]:
    """Nominal eccentricity plus a vector (magnitude [m], angle [deg]): (magnitude, phase)."""
    if nominal == 0:
        return magnitude, angle_deg
    z = nominal * np.exp(1j * math.radians(phase_deg)) \
        + magnitude * np.exp(1j * math.radians(angle_deg))
    return float(abs(z)), float(math.degrees(np.angle(z)) % 360.0)


def _graded(tolerances, gearbox: sim.Gearbox):
    """The tolerances a unit is drawn with and the planets' clearance range [m] (None:
    relative): a named grade's values in place of the fields it replaces."""
    values = grade_values(tolerances.grade, gearbox)
    if values is None:
        return tolerances, None
    graded = replace(tolerances, pin_error_radial=values.pin_error,
                     pin_error_tangential=values.pin_error,
                     eccentricity_sun=values.eccentricity_sun,
                     eccentricity_planet=values.eccentricity_planet,
                     eccentricity_ring=values.eccentricity_ring,
                     clearance=values.clearance_spread,
                     planet_clearance=0.0 if values.clearance_range else
                     tolerances.planet_clearance)
    return graded, values.clearance_range


def _spread(changes: dict, nominal: dict, tolerances, groups: dict, draws) -> None:
    """Each parameter of ``groups`` (as :data:`RELATIVE`) at ``nominal * (1 + spread * U)``,
    one draw of ``draws`` each in order, into ``changes`` (a spread of 0 keeps its draw
    unused and the nominal value exactly)."""
    u = iter(draws)
    for group, parameters in groups.items():
        spread = getattr(tolerances, group)
        for section, name in parameters:
            draw = next(u)
            if spread:
                changes[section][name] = getattr(nominal[section], name) * (1.0 + spread * draw)


def _perturb(gearbox: sim.Gearbox, bearing: sim.Bearing, tolerances, relative, pins,
             eccentricities, added, planet_clearances, planet_stiffnesses
             ) -> tuple[sim.Gearbox, sim.Bearing]:
    """Gearbox and bearing with draws applied: ``relative`` one U(-1, 1) per RELATIVE
    parameter; ``pins`` (2, n_planets) U(-1, 1); ``eccentricities`` (n_planets + 2, 2)
    of (U(0, 1), phase [deg]); ``added`` one U(-1, 1) per RELATIVE_ADDED parameter;
    ``planet_clearances`` and ``planet_stiffnesses`` n_planets U(-1, 1) each."""
    tolerances, clearance_range = _graded(tolerances, gearbox)
    changes = {"gearbox": {}, "bearing": {}}
    nominal = {"gearbox": gearbox, "bearing": bearing}
    _spread(changes, nominal, tolerances, RELATIVE, relative)
    n = gearbox.n_planets
    for row, name in enumerate(("pin_error_radial", "pin_error_tangential")):
        value = getattr(tolerances, name)
        if value:
            base = getattr(gearbox, name) or (0.0,) * n
            changes["gearbox"][name] = tuple(float(b + value * d)
                                             for b, d in zip(base, pins[row], strict=True))
    ecc = iter(eccentricities)
    value = tolerances.eccentricity_sun
    magnitude, angle = next(ecc)
    if value:
        (changes["gearbox"]["eccentricity_sun"],
         changes["gearbox"]["eccentricity_sun_phase_deg"]) = _add_eccentricity(
            gearbox.eccentricity_sun, gearbox.eccentricity_sun_phase_deg, value * magnitude,
            angle)
    planets = [next(ecc) for _ in range(n)]
    value = tolerances.eccentricity_planet
    if value:
        base = gearbox.eccentricity_planets or (0.0,) * n
        phases = gearbox.eccentricity_planet_phases_deg or (0.0,) * n
        pairs = [_add_eccentricity(b, p, value * m, a)
                 for b, p, (m, a) in zip(base, phases, planets, strict=True)]
        changes["gearbox"]["eccentricity_planets"] = tuple(m for m, _ in pairs)
        changes["gearbox"]["eccentricity_planet_phases_deg"] = tuple(a for _, a in pairs)
    magnitude, angle = next(ecc)
    value = tolerances.eccentricity_ring
    if value:
        (changes["gearbox"]["eccentricity_ring"],
         changes["gearbox"]["eccentricity_ring_phase_deg"]) = _add_eccentricity(
            gearbox.eccentricity_ring, gearbox.eccentricity_ring_phase_deg, value * magnitude,
            angle)
    # Schema 2.0's draws end here; what follows was added after it (steps 4 to 6).
    _spread(changes, nominal, tolerances, RELATIVE_ADDED, added)
    unit_bearing = {k: changes["bearing"].get(k, getattr(bearing, k))
                    for k in ("clearance", "contact_stiffness")}
    if clearance_range is not None:
        low, high = clearance_range
        changes["gearbox"]["bearing_clearances"] = tuple(  # within [low, high] exactly
            float(min(low + (high - low) * 0.5 * (1.0 + d), high)) for d in planet_clearances)
    elif tolerances.planet_clearance:
        base = gearbox.bearing_clearances or (unit_bearing["clearance"],) * n
        changes["gearbox"]["bearing_clearances"] = tuple(
            float(b * (1.0 + tolerances.planet_clearance * d))
            for b, d in zip(base, planet_clearances, strict=True))
    if tolerances.planet_contact_stiffness:
        base = gearbox.bearing_contact_stiffnesses or (unit_bearing["contact_stiffness"],) * n
        changes["gearbox"]["bearing_contact_stiffnesses"] = tuple(
            float(b * (1.0 + tolerances.planet_contact_stiffness * d))
            for b, d in zip(base, planet_stiffnesses, strict=True))
    return replace(gearbox, **changes["gearbox"]), replace(bearing, **changes["bearing"])


def _n_relative(groups=RELATIVE) -> int:
    return sum(len(p) for p in groups.values())


def unit_parameters(config, unit: int) -> tuple[sim.Gearbox, sim.Bearing]:
    """The gearbox and planet bearing of unit ``unit`` of a :class:`GenerateConfig`.

    ``unit = NO_UNIT`` (-1), and every unit of a config whose tolerances are all 0,
    is the nominal gearbox and bearing.

    Raises
    ------
    ValueError
        For a unit outside ``-1 <= unit < dataset.units``.
    """
    base = config.base_case()
    units = config.dataset.units
    if unit == NO_UNIT:
        return base.gearbox, base.bearing
    if not 0 <= unit < units:
        raise ValueError(f"unit = {unit}: accepted {NO_UNIT} (none) or 0 <= unit < "
                         f"dataset.units = {units}")
    rng = unit_generator(config.dataset.seed, unit)
    n = base.gearbox.n_planets
    relative = rng.uniform(-1.0, 1.0, _n_relative())
    pins = rng.uniform(-1.0, 1.0, (2, n))
    eccentricities = np.column_stack([rng.uniform(0.0, 1.0, n + 2),
                                      rng.uniform(0.0, 360.0, n + 2)])
    # Schema 2.0's draws end here: every later draw comes after them (the module's order).
    added = rng.uniform(-1.0, 1.0, _n_relative(RELATIVE_ADDED))
    planet_clearances = rng.uniform(-1.0, 1.0, n)
    planet_stiffnesses = rng.uniform(-1.0, 1.0, n)
    return _perturb(base.gearbox, base.bearing, config.dataset.tolerances, relative, pins,
                    eccentricities, added, planet_clearances, planet_stiffnesses)


def extreme_units(config, gearbox: sim.Gearbox, bearing: sim.Bearing):
    """The units at the ends of every tolerance, to validate before any simulation.

    Yields (gearbox, bearing, name) for every relative parameter at -spread and at
    +spread, with the largest pin errors and eccentricities. Building them raises
    :class:`sim.ParameterError` (naming the field) for tolerances that reach outside a
    parameter's accepted range.
    """
    n = gearbox.n_planets
    tol = config.dataset.tolerances
    for sign, name in ((-1.0, "lowest"), (1.0, "highest")):
        relative = np.full(_n_relative(), sign)
        pins = np.full((2, n), sign)
        ecc = np.column_stack([np.ones(n + 2), np.zeros(n + 2)])
        added = np.full(_n_relative(RELATIVE_ADDED), sign)
        planets = np.full(n, sign)
        yield (*_perturb(gearbox, bearing, tol, relative, pins, ecc, added, planets, planets),
               name)


def unit_family(resolved: dict) -> str:
    """16 hex digits naming the population a dataset's units belong to.

    Two files of equal family hold the same unit u (the same gearbox), whatever else
    differs (records, length, effects): the hash of the nominal gearbox and bearing, the
    dataset seed, ``units`` and ``tolerances``. Splits by unit keep such units whole
    across files. A field added to the config since schema 2.0, at the value that gives
    schema 2.0's units (``datasets.added_fields.ADDED_AT_THEIR_OLD_VALUE``), leaves it as it was.
    """

    resolved = without_added_fields(resolved)
    ds = resolved.get("dataset") or {}
    bearing = {k: v for k, v in (resolved.get("bearing") or {}).items() if k != "name"}
    content = {"gearbox": resolved.get("gearbox"), "bearing": bearing,
               "seed": ds.get("seed"), "units": ds.get("units", 0),
               "tolerances": ds.get("tolerances")}
    return hashlib.sha256(json.dumps(content, sort_keys=True, default=str)
                          .encode()).hexdigest()[:16]


def mounting_generator(seed: int, unit: int) -> np.random.Generator:
    """The random stream of the angle at which unit ``unit``'s encoder disc is mounted."""
    return np.random.default_rng(np.random.SeedSequence([seed, ENCODER_SALT],
                                                        spawn_key=(unit + 1, 1)))


def unit_mounting_angle(config, unit: int) -> float:
    """The angle of unit ``unit``'s encoder line 0 from the carrier's zero [rad], uniform
    in [0, 2 pi): the disc is mounted once, at an angle of its own."""
    return float(mounting_generator(config.dataset.seed, unit).uniform(0.0, 2 * math.pi))


def unit_line_errors(config, unit: int):
    """The line errors of unit ``unit``'s encoder (``sim.encoder.Encoder.line_errors``),
    or None when the config has no encoder."""
    encoder = encoder_of(config)
    if encoder is None:
        return None
    return encoder.line_errors(encoder_generator(config.dataset.seed, unit))
