"""Named manufacturing tolerance grades: what a unit's geometric errors and clearances are
drawn within (``dataset.tolerances.grade``; docs/MODEL.md, "Manufacturing tolerance
grades").

A grade fixes three things of a unit (datasets/units.py draws them):

- the planet pins' position errors, +-``pin_error`` [m] radially and tangentially: half
  the ISO 286-1 standard tolerance IT of the carrier radius (a symmetric, js, field);
- each gear's eccentricity, a magnitude up to half its ISO 1328 radial runout tolerance
  F_r (a gear of eccentricity e alone has a runout of 2 e), at its reference diameter
  ``m z`` and module;
- the planet bearings' clearance: each planet's radial gap uniform within the ISO 5753-1
  group of its bore, or (``schema2_0``) the unit's one gap within a relative spread of
  ``bearing.clearance``.

``custom`` (the default) is no grade: the fields of :class:`datasets.schema.ToleranceSpace`
give every value, as schema 2.0 reads them. ``schema2_0`` is those fields' values in
``configs/dataset/default.yaml`` of schema 2.0, fixed as a named grade (about ten times
finer than ``iso_fine``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sim import ParameterError

CUSTOM = "custom"
"""The grade that is none: the config's fields give the values."""

IT_TABLE = ((3, 4, 6), (6, 5, 8), (10, 6, 9), (18, 8, 11), (30, 9, 13), (50, 11, 16),
            (80, 13, 19), (120, 15, 22), (180, 18, 25), (250, 20, 29), (315, 23, 32),
            (400, 25, 36), (500, 27, 40))
"""ISO 286-1:2010, Table 1 (values of standard tolerance grades), the IT5 and IT6 columns:
(upper end of the nominal size range [mm], IT5 [um], IT6 [um]); a range runs from the row
above's end (exclusive) to its own (inclusive), the first from 0."""

CLEARANCE_BORE = 25e-3
"""Bore [m] at which the grades read ISO 5753-1: the planet bearing's, a 6305's (the
6205's too). The table does not depend on the bearing's other dimensions."""

CLEARANCE_GROUPS = {"N": (5e-6, 20e-6)}
"""Radial internal clearance [m] of a deep-groove ball bearing of bore over 24 up to 30 mm,
unmounted, as a diametral clearance (min, max): ISO 5753-1:2009, Table 1 (radial ball
bearings with cylindrical bore), group N (the normal group)."""


def standard_tolerance(size: float, it: int) -> float:
    """ISO 286-1 standard tolerance IT5 or IT6 [m] of a nominal size [m] up to 500 mm."""
    column = {5: 1, 6: 2}[it]
    size_mm = size * 1e3
    for row in IT_TABLE:
        if size_mm <= row[0]:
            return row[column] * 1e-6
    raise ParameterError(f"dataset.tolerances.grade: a nominal size of {size_mm:g} mm is "
                         f"invalid: accepted up to {IT_TABLE[-1][0]} mm (ISO 286-1, Table 1)")


def runout_tolerance(diameter: float, module: float, quality: int) -> float:
    """ISO 1328 radial runout tolerance F_r [m] of a gear of reference diameter ``d`` [m]
    and normal module ``m_n`` [m] in accuracy class ``quality``.

    ISO 1328-2:1997, Annex B: ``F_r = 0.8 F_p = 0.24 m_n + 1.0 sqrt(d) + 5.6`` um (d and
    m_n in mm) in class 5, each class a factor sqrt(2) from the next (ISO 1328-1:1995's
    step), evaluated at the gear's own d and m_n: unrounded, where the standard's tables
    evaluate it at the geometric mean of a range of d and m_n and round it.
    """
    d, m = abs(diameter) * 1e3, module * 1e3
    return (0.24 * m + math.sqrt(d) + 5.6) * math.sqrt(2.0) ** (quality - 5) * 1e-6


@dataclass(frozen=True)
class Grade:
    """A named grade: its sources, or (``it`` None) its values fixed outright."""

    it: int | None = None
    """ISO 286-1 IT grade of the pin positions (on the carrier radius)."""
    gear_quality: int | None = None
    """ISO 1328 accuracy class of the sun, planets and ring."""
    clearance_group: str | None = None
    """ISO 5753-1 clearance group of the planet bearings (each planet's own draw)."""
    pin_error: float = 0.0
    """Fixed values (no standard): pins +-[m], every eccentricity up to [m] and the
    unit's relative clearance spread."""
    eccentricity: float = 0.0
    clearance_spread: float = 0.0


GRADES = {
    CUSTOM: None,
    "schema2_0": Grade(pin_error=1e-6, eccentricity=1e-6, clearance_spread=0.2),
    "iso_fine": Grade(it=5, gear_quality=5, clearance_group="N"),
    "iso_standard": Grade(it=6, gear_quality=6, clearance_group="N"),
}
"""The accepted ``dataset.tolerances.grade`` values."""


@dataclass(frozen=True)
class GradeValues:
    """What a grade gives for one nominal gearbox."""

    pin_error: float
    """Each pin's radial and tangential error is within +-pin_error [m]."""
    eccentricity_sun: float
    """Largest eccentricity magnitude [m] of the sun; of each planet; of the ring."""
    eccentricity_planet: float
    eccentricity_ring: float
    clearance_spread: float
    """Relative spread of the unit's ``bearing.clearance`` (0 under a clearance group)."""
    clearance_range: tuple[float, float] | None
    """Each planet's radial gap c [m] is uniform within it (half the diametral clearance),
    or None: the planets keep the unit's."""


def grade_values(name: str, gearbox) -> GradeValues | None:
    """The values grade ``name`` gives a unit of nominal gearbox ``gearbox`` (a
    :class:`sim.Gearbox`); None for ``custom``."""
    if name not in GRADES:
        raise ParameterError(f"dataset.tolerances.grade = {name!r} is invalid: accepted "
                             f"{', '.join(GRADES)}")
    grade = GRADES[name]
    if grade is None:
        return None
    if grade.it is None:
        e = grade.eccentricity
        return GradeValues(grade.pin_error, e, e, e, grade.clearance_spread, None)
    m = gearbox.module
    runout = {part: runout_tolerance(m * z, m, grade.gear_quality)
              for part, z in (("sun", gearbox.z_sun), ("planet", gearbox.z_planet),
                              ("ring", gearbox.z_ring))}
    low, high = CLEARANCE_GROUPS[grade.clearance_group]
    return GradeValues(pin_error=0.5 * standard_tolerance(gearbox.carrier_radius, grade.it),
                       eccentricity_sun=0.5 * runout["sun"],
                       eccentricity_planet=0.5 * runout["planet"],
                       eccentricity_ring=0.5 * runout["ring"],
                       clearance_spread=0.0, clearance_range=(0.5 * low, 0.5 * high))
