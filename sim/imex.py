"""The IMEX step: the planet bearings' races implicit, every other coordinate explicit.

Today's RK4 step (:mod:`sim.integrate`) is bounded by the races' modes on their pins and
contacts, 11-14 kHz, while the record lives below 2.6 kHz. ``signal.integrator="imex"``
integrates the same model, the same right-hand side (:func:`sim.rhs.accelerations`),
with the additive Runge-Kutta pair ARS(3,4,3) of Ascher, Ruuth & Spiteri (Appl. Numer.
Math. 25, 1997, section 2.7), split by rows:

- each planet's inner and outer race (4 coordinates) is implicit: its part is
  L-stable, so the race modes are damped while their response below them is kept;
- every other coordinate is explicit: that part's stability polynomial is classical
  RK4's, so it keeps RK4's margin on the fastest mode it sees, the gearbox's with the
  races held (3.6 kHz by default), and the step (``signal.imex_max_step``, 65 us at
  5120 Hz) is 3.3 times today's.

Each implicit stage takes one Newton step per planet from the stage's explicit
prediction: a 4 x 4 system of the races' constant linear stiffness and damping and the
balls' tangent contact stiffness (:func:`sim.rhs.ball_set_stiffness`), that stiffness
and the system's factors taken at the step's first implicit stage and kept for its
other two (a simplified Newton step: the contacts move too little within a step to
need more; it saves a third of the step's time, ``experiments/imex_step_cost.py``). The other
coordinates feel the races only through linear springs and dampers (the pins, the fits),
so their accelerations are corrected for the Newton step exactly, without another
right-hand side. Measured against RK4 in ``experiments/step_imex.py``; the cases where
the split does not hold (the races' modes not well above the explicit part's fastest, or
that mode past the explicit margin at the step) are refused by :func:`imex_refusal`
before any integration.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import scipy.linalg

from .assembly import IN_ETA, IN_ZETA, OUT_ETA, OUT_ZETA
from .modal import solve_modes
from .rhs import accelerations, rhs_arrays, without_faults
from .static import jacobian
from .stepping import CHECK_EVERY, STATUS_NONFINITE, STATUS_OK

GAMMA = 0.4358665215
"""The implicit part's diagonal, the root of 6 g^3 - 18 g^2 + 9 g - 1 near 0.436."""
_B1 = -1.5 * GAMMA ** 2 + 4.0 * GAMMA - 0.25
_B2 = 1.5 * GAMMA ** 2 - 5.0 * GAMMA + 1.25
A_EXPLICIT = np.array([[0.0, 0.0, 0.0, 0.0],
                       [GAMMA, 0.0, 0.0, 0.0],
                       [0.3212788860, 0.3966543747, 0.0, 0.0],
                       [-0.105858296, 0.5529291479, 0.5529291479, 0.0]])
A_IMPLICIT = np.array([[0.0, 0.0, 0.0, 0.0],
                       [0.0, GAMMA, 0.0, 0.0],
                       [0.0, (1.0 - GAMMA) / 2.0, GAMMA, 0.0],
                       [0.0, _B1, _B2, GAMMA]])
WEIGHTS = np.array([0.0, _B1, _B2, GAMMA])
NODES = np.array([0.0, GAMMA, (1.0 + GAMMA) / 2.0, 1.0])
"""ARS(3,4,3): both parts share the weights and the nodes."""
EXPLICIT_MARGIN = 1.66
"""omega dt allowed on the explicit part's fastest mode: today's RK4 margin on its own
(sim/integrate.py), 1.7 inside the stability limit both parts share (2.83)."""
SEPARATION = 2.5
"""The races' slowest mode (the rest held) must stand this far above the explicit part's
fastest: the races then follow the gearbox's motion nearly statically, which the
implicit part keeps (3.2 by default)."""
RACE_OFFSETS = (IN_ZETA, IN_ETA, OUT_ZETA, OUT_ETA)
"""A planet's race coordinates, from its block start, in :func:`sim.rhs.ball_set_forces`'
order (inner then outer, zeta then eta)."""


def race_coordinates(model) -> np.ndarray:
    """Each planet's race coordinates, ``(n_planets, 4)``."""
    return np.array([[model.planet_block(p) + k for k in RACE_OFFSETS]
                     for p in range(model.case.gearbox.n_planets)], np.int64)


def _csr_entries(ptr, idx, val):
    rows = np.repeat(np.arange(ptr.size - 1), np.diff(ptr))
    return rows, np.asarray(idx), np.asarray(val)


def imex_arrays(model, args: tuple) -> tuple:
    """What :func:`imex` reads beside :func:`sim.rhs.rhs_arrays`' tuple.

    ``race`` (n_planets, 4); ``is_race`` per coordinate; the races' own stiffness and
    damping blocks ``(n_planets, 4, 4)`` (every linear element on them, the rotating
    frame's terms included); and the entries of the linear stiffness and damping that
    couple a race to any other coordinate: (row, race slot p * 4 + k, value), which the
    explicit rows' correction reads. Raises ValueError where a race couples linearly to
    another planet's race (the per-planet solve assumes none does).
    """
    race = race_coordinates(model)
    n = model.n_dof
    slot = np.full(n, -1, np.int64)
    slot[race.ravel()] = np.arange(race.size)
    is_race = slot >= 0
    blocks, couplings = [], []
    for ptr, idx, val in ((args[0], args[1], args[2]), (args[3], args[4], args[5])):
        rows, cols, vals = _csr_entries(ptr, idx, val)
        block = np.zeros((race.shape[0], 4, 4))
        for r, c, x in zip(rows, cols, vals, strict=True):
            if is_race[r] and is_race[c]:
                if slot[r] // 4 != slot[c] // 4:
                    raise ValueError(f"coordinates {model.names[r]} and {model.names[c]}: "
                                     "races of two planets coupled; the IMEX step solves "
                                     "each planet's races alone")
                block[slot[r] // 4, slot[r] % 4, slot[c] % 4] = x
        sel = ~is_race[rows] & is_race[cols]
        blocks.append(block)
        # by row, then race slot: the order sim.batch_imex's lanes take them in, so that
        # a batched record's corrections are subtracted in the same order
        order = np.lexsort((slot[cols[sel]], rows[sel]))
        couplings.append((rows[sel][order].astype(np.int64),
                          slot[cols[sel]][order].astype(np.int64),
                          vals[sel][order].astype(float)))
    (kr, kc, kv), (cr, cc, cv) = couplings
    return race, is_race, blocks[0], blocks[1], kr, kc, kv, cr, cc, cv


def imex_refusal(model, q0: np.ndarray, dt: float) -> str | None:
    """Why the IMEX step would not hold for this model at step ``dt`` [s], or None.

    From the healthy gearbox's tangent stiffness at the static start
    (:func:`sim.static.jacobian`, the faults left out, so that a compound and each of its
    faults alone get one answer): the
    explicit part's fastest mode (the gearbox with its races held) must keep
    omega dt <= :data:`EXPLICIT_MARGIN`, and the races' slowest mode (the rest held)
    must stand :data:`SEPARATION` times above it.
    """
    k, _ = jacobian(model, 0.0, q0, args=without_faults(rhs_arrays(model)))
    k = k - model.frame_stiffness
    masses = np.asarray(model.masses, float)
    race = np.zeros(model.n_dof, bool)
    race[race_coordinates(model).ravel()] = True
    names = list(model.names)
    # The explicit part's step holds on the magnitude of its fastest mode. A mesh slack at
    # the static start can leave it a slow mode of negative stiffness (a planet free to
    # turn while the races are held), which bounds no step: its eigenvalues are read as
    # they are, as solve_modes reads them, without its refusal of a negative one.
    held = k[np.ix_(~race, ~race)]
    w2 = scipy.linalg.eigh(0.5 * (held + held.T), np.diag(masses[~race]))[0]
    f_explicit = float(math.sqrt(np.max(np.abs(w2)))) / (2 * math.pi)
    try:
        alone = solve_modes(masses[race], k[np.ix_(race, race)],
                            [n for n, r in zip(names, race, strict=True) if r])
    except ValueError as err:  # the races themselves unstable there: nothing to follow
        return f"the races, the rest held, at the static start: {err}"
    f_race = float(np.min(alone.frequencies))
    omega_dt = 2 * math.pi * f_explicit * dt
    if omega_dt > EXPLICIT_MARGIN:
        return (f"the explicit part's fastest mode, {f_explicit:.0f} Hz, gives omega dt = "
                f"{omega_dt:.2f} at the step {dt * 1e6:.1f} us: accepted <= {EXPLICIT_MARGIN} "
                f"(a smaller signal.imex_max_step, <= "
                f"{EXPLICIT_MARGIN / (2 * math.pi * f_explicit) * 1e6:.1f} us)")
    if f_race < SEPARATION * f_explicit:
        return (f"the races' slowest mode, {f_race:.0f} Hz, stands {f_race / f_explicit:.2f} "
                f"times above the explicit part's fastest ({f_explicit:.0f} Hz): accepted "
                f">= {SEPARATION} (the races must follow the gearbox nearly statically)")
    return None


@numba.njit(cache=True, inline="always")
def _factor4(m):
    """Factor the 4 x 4 matrix ``m`` in place, ``m = L U``, by Gaussian elimination
    without pivoting: U on and above the diagonal, L's multipliers below it (its unit
    diagonal implied). The races' Jacobian is a mass term plus springs, contacts and
    dampers: its symmetric part is positive definite (the rotating frame's terms are
    1e-4 of the diagonal), where elimination needs no pivot. Inline, as LAPACK's call
    costs more than the arithmetic at this size; :func:`sim.batch_imex.batch_imex`
    repeats these operations in this order over its records."""
    for col in range(4):
        for r in range(col + 1, 4):
            f = m[r, col] / m[col, col]
            for c in range(col + 1, 4):
                m[r, c] -= f * m[col, c]
            m[r, col] = f


@numba.njit(cache=True, inline="always")
def _substitute4(m, b):
    """Solve ``L U x = b`` in place (``b`` becomes x) from :func:`_factor4`'s ``m``."""
    for col in range(4):
        for r in range(col + 1, 4):
            b[r] -= m[r, col] * b[col]
    for r in range(3, -1, -1):
        s = b[r]
        for c in range(r + 1, 4):
            s -= m[r, c] * b[c]
        b[r] = s / m[r, r]


@numba.njit(cache=True)
def imex(q, v, t0, dt, n_steps, rec_kind, rec_dof, rec_offset, args, arrays, newton):
    """Integrate from (q, v) at t0 with n_steps IMEX steps of dt [s], in place.

    ``args`` is :func:`sim.rhs.rhs_arrays`' tuple, ``arrays`` :func:`imex_arrays`';
    ``newton`` the Newton iterations of each implicit stage (1 suffices,
    ``experiments/step_imex.py``). Records as :func:`sim.integrate.rk4` does (the
    velocity, or the acceleration at the step's start). Returns
    ``(records, status, steps_done)``.
    """
    (k_ptr, k_idx, k_val, c_ptr, c_idx, c_val, force, masses, m_idx, m_coef, m_k, m_c,
     m_phase, m_fourier, m_rate, b_index, b_params, faults, work, fx) = args
    race, is_race, k_block, c_block, kr, kc, kv, cr, cc, cv = arrays
    n = q.shape[0]
    n_p = race.shape[0]
    out = np.empty((rec_kind.shape[0], n_steps))
    fq, fv = np.zeros((4, n)), np.zeros((4, n))
    qs, vs, acc = np.empty(n), np.empty(n), np.empty(n)
    aq, av = np.empty((n_p, 4)), np.empty((n_p, 4))
    stiff = np.zeros((n_p, 3))
    lu, rhs, dq = np.empty((n_p, 4, 4)), np.empty(4), np.zeros(4 * n_p)
    gdt = GAMMA * dt
    inv = 1.0 / gdt
    # What the step leaves constant, once: each planet's linear Jacobian
    # m / (gamma dt)^2 + K + C / (gamma dt), and the corrections' coefficients.
    jac0 = np.empty((n_p, 4, 4))
    for p in range(n_p):
        for a in range(4):
            for b in range(4):
                jac0[p, a, b] = k_block[p, a, b] + c_block[p, a, b] * inv
            jac0[p, a, a] += masses[race[p, a]] * inv * inv
    k_coef = np.empty(kr.shape[0])
    for e in range(kr.shape[0]):
        k_coef[e] = kv[e] / masses[kr[e]]
    c_coef = np.empty(cr.shape[0])
    for e in range(cr.shape[0]):
        c_coef[e] = cv[e] * inv / masses[cr[e]]
    # dt times each row's tableau entry: the races' implicit, the others' explicit
    weight = np.empty((4, 4, n))
    for s in range(4):
        for j in range(4):
            for i in range(n):
                weight[s, j, i] = dt * (A_IMPLICIT[s, j] if is_race[i] else A_EXPLICIT[s, j])
    for step in range(n_steps):
        t = t0 + step * dt
        for s in range(4):
            for i in range(n):
                qs[i], vs[i] = q[i], v[i]
            for j in range(s):
                for i in range(n):
                    qs[i] += weight[s, j, i] * fq[j, i]
                    vs[i] += weight[s, j, i] * fv[j, i]
            ts = t + NODES[s] * dt
            if s == 0:
                accelerations(ts, qs, vs, acc, k_ptr, k_idx, k_val, c_ptr, c_idx, c_val,
                              force, masses, m_idx, m_coef, m_k, m_c, m_phase, m_fourier,
                              m_rate, b_index, b_params, faults, work, fx, None)
                for r in range(rec_kind.shape[0]):
                    i = rec_dof[r]
                    out[r, step] = (v[i] if rec_kind[r] == 0 else acc[i]) + rec_offset[r]
            else:
                # The races' stage values: Q = Aq + gamma dt V, V = Av + gamma dt a(Q, V),
                # from the prediction V = Av.
                for p in range(n_p):
                    for k in range(4):
                        i = race[p, k]
                        aq[p, k], av[p, k] = qs[i], vs[i]
                        qs[i] = qs[i] + gdt * vs[i]
                for i in range(dq.shape[0]):
                    dq[i] = 0.0
                for it in range(newton):
                    # The Jacobian is the step's: the balls' tangent stiffness and the
                    # factors at its first implicit stage, kept for the later ones (a
                    # stage moves the contacts too little to need its own)
                    fresh = s == 1 and it == 0
                    if fresh:
                        stiff[:, :] = 0.0
                        accelerations(ts, qs, vs, acc, k_ptr, k_idx, k_val, c_ptr, c_idx,
                                      c_val, force, masses, m_idx, m_coef, m_k, m_c, m_phase,
                                      m_fourier, m_rate, b_index, b_params, faults, work, fx,
                                      stiff)
                    else:
                        accelerations(ts, qs, vs, acc, k_ptr, k_idx, k_val, c_ptr, c_idx,
                                      c_val, force, masses, m_idx, m_coef, m_k, m_c, m_phase,
                                      m_fourier, m_rate, b_index, b_params, faults, work, fx,
                                      None)
                    if it > 0:
                        for i in range(dq.shape[0]):
                            dq[i] = 0.0
                    for p in range(n_p):
                        # m (V - Av) / (gamma dt) = F(Q, V), its Jacobian in Q
                        for a in range(4):
                            i = race[p, a]
                            rhs[a] = masses[i] * (acc[i] - (vs[i] - av[p, a]) * inv)
                        if fresh:
                            jac = lu[p]
                            for a in range(4):
                                for b in range(4):
                                    jac[a, b] = jac0[p, a, b]
                            h0, h1, h2 = stiff[p, 0], stiff[p, 1], stiff[p, 2]
                            for a0, sign_a in ((0, 1.0), (2, -1.0)):
                                for b0, sign_b in ((0, 1.0), (2, -1.0)):
                                    sg = sign_a * sign_b
                                    jac[a0, b0] += sg * h0
                                    jac[a0, b0 + 1] += sg * h1
                                    jac[a0 + 1, b0] += sg * h1
                                    jac[a0 + 1, b0 + 1] += sg * h2
                            _factor4(jac)
                        _substitute4(lu[p], rhs)
                        for a in range(4):
                            i = race[p, a]
                            qs[i] += rhs[a]
                            vs[i] += rhs[a] * inv
                            dq[4 * p + a] += rhs[a]
                # The other coordinates feel the races through linear elements only: their
                # accelerations follow the Newton step exactly.
                for e in range(kr.shape[0]):
                    acc[kr[e]] -= k_coef[e] * dq[kc[e]]
                for e in range(cr.shape[0]):
                    acc[cr[e]] -= c_coef[e] * dq[cc[e]]
                for p in range(n_p):
                    for k in range(4):
                        i = race[p, k]
                        acc[i] = (vs[i] - av[p, k]) * inv
            for i in range(n):
                fq[s, i] = vs[i]
                fv[s, i] = acc[i]
        for i in range(n):
            qs[i], vs[i] = 0.0, 0.0
        for s in range(4):
            for i in range(n):
                qs[i] += WEIGHTS[s] * fq[s, i]
                vs[i] += WEIGHTS[s] * fv[s, i]
        for i in range(n):
            q[i] += dt * qs[i]
            v[i] += dt * vs[i]
        if step % CHECK_EVERY == 0:
            for i in range(n):
                if not (math.isfinite(q[i]) and math.isfinite(v[i])):
                    return out, STATUS_NONFINITE, step
    return out, STATUS_OK, n_steps
