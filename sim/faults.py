"""Planet-bearing faults: how each kind changes a ball's contact deflection.

A fault adds ``w`` to the contact deflection of B11,
``delta_j = (q_inner - q_outer) . e_j - c + w_j``, where e_j points at ball j
(angle phi_j in the bearing's axes, measured from the planet's radial axis).

Distributed faults (waviness, Wardle 1988; Choudhury & Tandon 1998):

- inner race, fixed in the carrier frame: ``w = Pi cos(N_i phi_j)``;
- outer race, turning with the planet at omega_o^c: ``w = Pi cos(N_o (phi_j - omega_o^c t))``;
- balls, each spinning at omega_b relative to the cage and touching the
  races at two opposite points: ``w = Pi [cos(N_b psi) + cos(N_b (psi + pi))]``,
  psi = omega_b t (so odd orders, a shape of constant diameter, excite nothing).

Localized faults (spalls) remove contact depth while a ball is over them,
``w = -h s(u)``, u in [0, 1] the position across the spall:

- the depth h is the spall's depth C_d, capped at the depth a ball of
  radius R can reach in a spall of width b, ``R - sqrt(R^2 - b^2 / 4)``;
- the shape s is flat (1) in the middle and rises from 0 with a raised
  cosine over the first and last ``edge_fraction`` of the width (entry and
  exit, as in Sawalhi & Randall 2008); edge_fraction = 0 is the
  rectangular drop;
- race angles are measured from the centre of the static load zone
  (:func:`sim.static.planet_bearing_load`), where ball 0 also starts;
- an inner-race spall stays at its angle in the carrier frame; an
  outer-race spall turns with the planet; a ball spall (on ball 0) meets
  the outer race when the spall faces outwards and the inner race half a
  spin later, so it strikes twice per spin.
"""

from __future__ import annotations

import math

import numpy as np

from .parameters import FAULT_KINDS
from .static import planet_bearing_load

FIELDS = ("kind", "planet", "order", "amplitude", "position", "half_width", "depth", "edge")
"""Columns of a packed fault row (angles in rad, lengths in m)."""


def effective_depth(depth: float, width: float, ball_diameter: float) -> float:
    """Depth a ball reaches in a spall [m]: C_d capped by the ball's curvature."""
    radius = 0.5 * ball_diameter
    reach = radius - math.sqrt(max(radius * radius - 0.25 * width * width, 0.0))
    return min(depth, reach)


def pack_faults(case) -> np.ndarray:
    """Faults of a case as a float array ``(n_faults, 8)``, columns :data:`FIELDS`."""
    if case is None or not case.faults:
        return np.zeros((0, len(FIELDS)))
    _, load_angle = planet_bearing_load(case)
    return pack_fault_rows(case.faults, case.bearing, load_angle)


def pack_fault_rows(faults, bearing, load_angle: float) -> np.ndarray:
    """Faults on a bearing as a float array ``(n_faults, 8)``, columns :data:`FIELDS`.

    Parameters
    ----------
    faults : sequence of sim.Fault
        The faults (each row keeps its ``planet``).
    bearing : sim.Bearing
        Their bearing (the surfaces' radii and the ball's, for widths and depths).
    load_angle : float
        Centre of the static load zone in the bearing's axes [rad], from which race
        spalls are placed (a ball spall is placed from the ball's outer-race contact).

    Shared by the planet bearings (:func:`pack_faults`) and the test rig
    (:mod:`sim.rig`).
    """
    if not faults:
        return np.zeros((0, len(FIELDS)))
    br = bearing
    rows = []
    for fault in faults:
        code = FAULT_KINDS.index(fault.kind)
        if fault.distributed:
            rows.append([code, fault.planet, fault.order, fault.amplitude, 0, 0, 0, 0])
            continue
        surface = {"inner": br.inner_race_radius, "outer": br.outer_race_radius,
                   "ball": 0.5 * br.ball_diameter}[fault.part]
        # Race spalls are placed from the load-zone centre; a ball spall from the ball's
        # contact with the outer race (ball 0 starts at the load-zone centre).
        offset = load_angle if fault.part != "ball" else 0.0
        rows.append([code, fault.planet, 0, 0, offset + math.radians(fault.position_deg),
                     0.5 * fault.width / surface,
                     effective_depth(fault.depth, fault.width, br.ball_diameter),
                     fault.edge_fraction])
    return np.array(rows, dtype=float)
