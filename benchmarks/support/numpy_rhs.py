"""A plain NumPy right-hand side of the assembled model, the baseline of the speed benchmark.

This is what a careful NumPy user would write for :class:`sim.assembly.Model`
without numba: every term of :func:`sim.rhs.accelerations` (linear elements,
time-varying meshes, Hertzian ball contacts and the fault deflection terms
of :mod:`sim.faults`) as whole-array operations, vectorised over the
meshes and their harmonics, over the bearings and their balls, and over the
faults. It reads the same assembled arrays and calls none of
the numba functions, so ``tests/sim/test_numpy_rhs.py`` can check that it
is the same model term by term; only its speed differs.

Constant arrays are prepared once (:class:`NumpyRHS`), as anyone timing a
NumPy right-hand side would: the sparse linear matrix is made dense (at 35 x
70 a dense product is faster in NumPy than a sparse one), and each fault
becomes a row of coefficients, so that all waviness terms are one array
expression, all spalls another, and a matrix product sums them per bearing.

All quantities are SI: t [s], q [m or rad], v [m/s or rad/s], accelerations
[m/s^2 or rad/s^2].
"""

from __future__ import annotations

import math

import numpy as np

from sim.parameters import FAULT_KINDS

TWO_PI = 2.0 * math.pi
_CODE = {kind: code for code, kind in enumerate(FAULT_KINDS)}


def _wrap(angle: np.ndarray, period: float | np.ndarray = TWO_PI) -> np.ndarray:
    """Angles to [-period/2, period/2) [rad]; for 2 pi, the formula of :func:`sim.rhs._wrap`."""
    return angle - period * np.floor((angle + 0.5 * period) / period)


def spall_profile(offset: np.ndarray, half_width: np.ndarray, edge: np.ndarray,
                  rectangular: np.ndarray | None = None) -> np.ndarray:
    """Relative depth (0..1) of spalls at angular offsets from their centres.

    Parameters
    ----------
    offset : ndarray
        Angle from the spall centre, wrapped to [-pi, pi) [rad].
    half_width, edge : ndarray
        Half width [rad] (> 0) and edge fraction (0..0.5) of each spall,
        broadcastable to ``offset``.
    rectangular : ndarray, optional
        1.0 where ``edge`` is 0 (no ramps), else 0.0; computed when omitted.

    Returns
    -------
    ndarray
        Flat 1 across the middle, raised-cosine ramps over the first and last
        ``edge`` of the width, 0 outside (strictly, as in :func:`sim.rhs.spall_profile`).
    """
    if rectangular is None:
        rectangular = (np.asarray(edge) <= 0.0).astype(float)
    u = 0.5 * (offset + half_width) / half_width  # 0..1 across the spall
    # Distance from the nearer edge, capped at the ramp length: the ramp is then
    # 0.5 (1 - cos(pi m / edge)), exactly 1 (cos(pi) = -1) on the flat middle.
    ramp_len = np.maximum(edge, 0.0)
    m = np.minimum(np.minimum(u, 1.0 - u), ramp_len)
    ramp = 0.5 - 0.5 * np.cos(np.pi * m / (ramp_len + rectangular))
    # Masks as 0/1 factors: a rectangular spall is flat (1) wherever it is inside.
    return (ramp + rectangular * (1.0 - ramp)) * (np.abs(offset) < half_width)


class NumpyRHS:
    """NumPy accelerations of one assembled model, its constants prepared once.

    Parameters
    ----------
    model : sim.assembly.Model
        The assembled model (either bearing model).

    Notes
    -----
    Call it as ``f(t, y)`` with ``y = [q, v]`` (what ``scipy.integrate.solve_ivp``
    expects) to get ``[v, a]``, or use :meth:`accelerations`.
    """

    def __init__(self, model):
        self.n = model.n_dof
        lin = model.linear.toarray()
        self.stiffness = lin[:, : self.n]  # L = [K | C]: the force is -(K q + C v)
        self.damping = lin[:, self.n:]
        self.force = np.asarray(model.force, float)
        self.inv_mass = 1.0 / np.asarray(model.masses, float)
        # Meshes: rows G (n_mesh, n), mean k and c, phase, and the Fourier table of the
        # side (sun meshes are the first half, ring meshes the second) of each mesh.
        self.mesh_rows = np.asarray(model.mesh_rows, float)
        n_mesh = self.mesh_rows.shape[0]
        side = (np.arange(n_mesh) >= n_mesh // 2).astype(int)
        self.fourier_cos = model.mesh_fourier[side, :, 0]  # (n_mesh, H)
        self.fourier_sin = model.mesh_fourier[side, :, 1]
        self.harmonics = np.arange(1, model.mesh_fourier.shape[1] + 1)
        self.mesh_k = np.asarray(model.mesh_stiffness, float)
        self.mesh_c = np.asarray(model.mesh_damping, float)
        self.mesh_phase = np.asarray(model.mesh_phase, float)
        self.mesh_rate = float(model.mesh_rate)
        # Bearings: the linear reduction has no race coordinates and no ball contacts.
        self.bearings = model.bearing_model == "nonlinear"
        bp = model.ball_params
        self.n_balls = int(bp[0])
        self.contact_k, self.clearance = float(bp[1]), float(bp[2])
        self.cage_speed, self.cage_phase = float(bp[3]), float(bp[4])
        self.planet_speed, self.ball_spin = float(bp[5]), float(bp[6])
        self.ball_offsets = TWO_PI / self.n_balls * np.arange(self.n_balls)
        if self.bearings:
            idx = np.asarray(model.bearing_index, dtype=np.int64)
            self.inner_z, self.inner_e = idx[:, 0], idx[:, 1]
            self.outer_z, self.outer_e = idx[:, 2], idx[:, 3]
            self.n_bearings = idx.shape[0]
        else:
            self.n_bearings = 0
        self._prepare_faults(np.asarray(model.faults, float).reshape(-1, 8))

    def _prepare_faults(self, faults: np.ndarray) -> None:
        """Per-fault constants, so that every kind is one branch-free array expression.

        Every fault's argument is ``x = s phi + x0 + r t`` (phi the ball angle):
        race waviness and race spalls see the ball's angle on the race (s = 1),
        turning with the planet for the outer race (r = -omega_o^c); ball
        faults see the ball's own spin angle (s = 0, r = omega_b). The faults
        of each bearing are summed by an incidence matrix, a product rather
        than a scatter loop.
        """
        kind = faults[:, 0].astype(np.int64)
        on_ball = np.isin(kind, (_CODE["distributed_ball"], _CODE["localized_ball"]))
        on_outer = np.isin(kind, (_CODE["distributed_outer"], _CODE["localized_outer"]))
        local = kind >= _CODE["localized_inner"]
        col = np.newaxis
        slope = np.where(on_ball, 0.0, 1.0)[:, col]
        rate = np.where(on_ball, self.ball_spin, np.where(on_outer, -self.planet_speed, 0.0))
        incidence = np.zeros((self.n_bearings, faults.shape[0]))
        if self.n_bearings:
            incidence[faults[:, 1].astype(np.int64), np.arange(faults.shape[0])] = 1.0
        self.has_faults = bool(faults.shape[0]) and self.n_bearings > 0
        # Distributed: w = Pi [cos(N x) + b cos(N (x + pi))], b = 1 for balls (two contacts).
        d = ~local
        self.wavy_slope, self.wavy_rate = slope[d], rate[d][:, col]
        self.wavy_order, self.wavy_amp = faults[d, 2:3], faults[d, 3:4]
        self.wavy_twin = np.where(on_ball[d], 1.0, 0.0)[:, col] * self.wavy_amp
        self.wavy_incidence = incidence[:, d]
        # Localized: w = -h s(x), race spalls at x0 = -position, the ball
        # spall at x0 = +position and only on ball 0 (the faulty ball).
        self.spall_slope, self.spall_rate = slope[local], rate[local][:, col]
        pos = faults[local, 4:5]
        self.spall_start = np.where(on_ball[local][:, col], pos, -pos)
        self.spall_half, self.spall_edge = faults[local, 5:6], faults[local, 7:8]
        self.spall_rect = (self.spall_edge <= 0.0).astype(float)
        # A ball spall meets a race twice per spin (psi = 0 and pi): angles are wrapped
        # with a period of pi, so one profile gives the nearer contact (spalls are narrower
        # than pi / 2, so the two never overlap and this equals the maximum of the two).
        self.spall_period = np.where(on_ball[local], np.pi, TWO_PI)[:, col]
        balls = np.ones((int(local.sum()), self.n_balls))
        balls[on_ball[local], 1:] = 0.0
        self.spall_depth = -faults[local, 6:7] * balls
        self.spall_incidence = incidence[:, local]

    def fault_deflection(self, t: float, phi: np.ndarray) -> np.ndarray:
        """Faults' deflection terms w of every ball of every bearing at time t [m].

        Parameters
        ----------
        t : float
            Time [s].
        phi : ndarray
            ``(n_balls,)`` ball angles in the bearing's axes [rad].

        Returns
        -------
        ndarray
            ``(n_bearings, n_balls)``, summed over the faults of each bearing.
        """
        w = np.zeros((self.n_bearings, phi.size))
        if self.wavy_amp.size:
            arg = self.wavy_order * (self.wavy_slope * phi + self.wavy_rate * t)
            wavy = self.wavy_amp * np.cos(arg) + self.wavy_twin * np.cos(arg + self.wavy_order
                                                                         * np.pi)
            w += self.wavy_incidence @ wavy
        if self.spall_depth.size:
            x = _wrap(self.spall_slope * phi + self.spall_start + self.spall_rate * t,
                      self.spall_period)
            shape = spall_profile(x, self.spall_half, self.spall_edge, self.spall_rect)
            w += self.spall_incidence @ (self.spall_depth * shape)
        return w

    def accelerations(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Accelerations of every coordinate at time t [s] of state (q, v).

        Returns
        -------
        ndarray
            ``(n_dof,)`` [m/s^2 or rad/s^2].
        """
        # Linear elements, rotating-frame terms and constant forces.
        f = self.force - self.stiffness @ q - self.damping @ v
        # Meshes: k_mean (1 + sum_h a_h cos(h tau) + b_h sin(h tau)) on the deflection g.q.
        d = self.mesh_rows @ q
        dd = self.mesh_rows @ v
        tau = TWO_PI * (self.mesh_rate * t + self.mesh_phase)
        h_tau = np.multiply.outer(tau, self.harmonics)
        rel = 1.0 + (self.fourier_cos * np.cos(h_tau) + self.fourier_sin * np.sin(h_tau)).sum(1)
        f -= (self.mesh_k * rel * d + self.mesh_c * dd) @ self.mesh_rows
        # Ball contacts: Q = K delta^1.5 in compression only, delta along each ball's angle.
        if self.n_bearings:
            phi = self.cage_phase + self.cage_speed * t + self.ball_offsets
            cos, sin = np.cos(phi), np.sin(phi)
            dz = q[self.inner_z] - q[self.outer_z]
            de = q[self.inner_e] - q[self.outer_e]
            delta = np.multiply.outer(dz, cos) + np.multiply.outer(de, sin) - self.clearance
            if self.has_faults:
                delta += self.fault_deflection(t, phi)
            delta = np.maximum(delta, 0.0)
            load = self.contact_k * delta * np.sqrt(delta)
            fz = load @ cos
            fe = load @ sin
            # Each bearing has its own race coordinates, so plain fancy indexing adds once.
            f[self.inner_z] -= fz
            f[self.inner_e] -= fe
            f[self.outer_z] += fz
            f[self.outer_e] += fe
        return f * self.inv_mass

    def __call__(self, t: float, y: np.ndarray) -> np.ndarray:
        """``dy/dt = [v, a]`` for ``y = [q, v]``, the form ``solve_ivp`` integrates."""
        q, v = y[: self.n], y[self.n:]
        return np.concatenate((v, self.accelerations(t, q, v)))


def numpy_accelerations(model, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Accelerations of a model at time t [s] and state (q, v), by NumPy alone.

    Prepares the constants on every call; for repeated calls use :func:`numpy_rhs`.

    Parameters
    ----------
    model : sim.assembly.Model
        The assembled model.
    t : float
        Time [s].
    q, v : ndarray
        Coordinates [m or rad] and velocities [m/s or rad/s].

    Returns
    -------
    ndarray
        Accelerations [m/s^2 or rad/s^2], equal to what
        :func:`sim.rhs.accelerations` writes.
    """
    return NumpyRHS(model).accelerations(t, np.asarray(q, float), np.asarray(v, float))


def numpy_rhs(model) -> NumpyRHS:
    """The right-hand side ``f(t, y)``, ``y = [q, v]``, for ``scipy.integrate.solve_ivp``."""
    return NumpyRHS(model)
