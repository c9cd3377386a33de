"""A frozen copy of the simulator's kernel at commit 76bd0b2, before schema 2's effects.

The speed benchmarks time today's kernel against it in one run (``benchmarks/sim_speed.py``),
so that a slowdown of the ideal path shows as a ratio, whatever the machine. It is the
right-hand side and the RK4 loop of ``sim/rhs.py`` and ``sim/integrate.py`` at 76bd0b2,
copied unchanged but for this docstring and :func:`frozen_args`; do not edit them. Given
the same assembled model it makes the same records as today's ideal path, bit for bit
(``tests/test_speed_scripts.py`` checks it).
"""

from __future__ import annotations

import math

import numba
import numpy as np

TWO_PI = 2.0 * math.pi
CHECK_EVERY = 256
STATUS_OK, STATUS_NONFINITE = 0, 1

FAULTS = 17
"""Position of the packed faults in today's :func:`sim.rhs.rhs_arrays` tuple."""


def frozen_args(args: tuple) -> tuple:
    """76bd0b2's argument tuple from today's :func:`sim.rhs.rhs_arrays` tuple.

    The ideal model's arrays are today's first 17; 76bd0b2 took the faults as
    ``(n_faults, 8)`` and the scratch array flat, today's lead with the record.
    """
    return args[:FAULTS] + (np.ascontiguousarray(args[FAULTS][0]),
                            np.zeros(args[FAULTS + 1].shape[1]))


@numba.njit(cache=True, inline="always")
def _wrap(angle):
    """Angle to [-pi, pi)."""
    return angle - TWO_PI * math.floor((angle + math.pi) / TWO_PI)


@numba.njit(cache=True, inline="always")
def spall_profile(offset, half_width, edge):
    """Relative depth (0..1) of a spall at an angular offset from its centre."""
    if offset <= -half_width or offset >= half_width:
        return 0.0
    u = 0.5 * (offset + half_width) / half_width
    if edge <= 0.0:
        return 1.0
    if u < edge:
        return 0.5 * (1.0 - math.cos(math.pi * u / edge))
    if u > 1.0 - edge:
        return 0.5 * (1.0 - math.cos(math.pi * (1.0 - u) / edge))
    return 1.0


@numba.njit(cache=True)
def fault_deflections(faults, planet, cage, step, t, planet_speed, ball_spin, w):
    """Add the faults' deflection terms of every ball of one bearing to ``w`` [m].

    Ball j stands at ``cage + j step`` [rad]. Waviness terms use the
    angle-addition recurrence across the balls (one sine and cosine per
    fault); a spall only reaches the balls nearest to it.
    """
    n_balls = w.shape[0]
    for f in range(faults.shape[0]):
        if int(faults[f, 1]) != planet:
            continue
        kind = int(faults[f, 0])
        if kind <= 1:  # race waviness, inner fixed in the carrier frame, outer turning
            order = faults[f, 2]
            start = order * (cage if kind == 0 else cage - planet_speed * t)
            c, s = math.cos(start), math.sin(start)
            cr, sr = math.cos(order * step), math.sin(order * step)
            for j in range(n_balls):
                w[j] += faults[f, 3] * c
                c, s = c * cr - s * sr, s * cr + c * sr
        elif kind == 2:  # ball waviness: both contacts of every ball
            psi = ball_spin * t
            order = faults[f, 2]
            dw = faults[f, 3] * (math.cos(order * psi) + math.cos(order * (psi + math.pi)))
            for j in range(n_balls):
                w[j] += dw
        elif kind <= 4:  # race spall, inner fixed in the carrier frame, outer turning
            centre = faults[f, 4] + (0.0 if kind == 3 else planet_speed * t)
            half_width = faults[f, 5]
            nearest = int(math.floor(_wrap(centre - cage) / step + 0.5))
            reach = int(half_width / step) + 1
            for k in range(nearest - reach, nearest + reach + 1):
                j = k % n_balls
                w[j] -= faults[f, 6] * spall_profile(_wrap(cage + k * step - centre),
                                                     half_width, faults[f, 7])
        else:  # spall on ball 0, meeting the outer then the inner race
            psi = faults[f, 4] + ball_spin * t
            depth = max(spall_profile(_wrap(psi), faults[f, 5], faults[f, 7]),
                        spall_profile(_wrap(psi - math.pi), faults[f, 5], faults[f, 7]))
            w[0] -= faults[f, 6] * depth


@numba.njit(cache=True)
def accelerations(t, q, v, a, k_ptr, k_idx, k_val, c_ptr, c_idx, c_val, force, masses, m_idx,
                  m_coef, m_k, m_c, m_phase, m_fourier, m_rate, b_index, b_params, faults, work):
    """Write the accelerations at time t [s] of state (q, v) into ``a``.

    ``work`` is scratch space of at least n_balls floats. Returns the largest
    ball load of the step [N] (for diagnostics).
    """
    n = q.shape[0]
    # Linear elements, rotating-frame terms and constant forces: a = f - K q - C v.
    for i in range(n):
        s = force[i]
        for k in range(k_ptr[i], k_ptr[i + 1]):
            s -= k_val[k] * q[k_idx[k]]
        for k in range(c_ptr[i], c_ptr[i + 1]):
            s -= c_val[k] * v[c_idx[k]]
        a[i] = s
    # Meshes: stiffness k_mean (1 + sum_h a_h cos(2 pi h tau) + b_h sin(2 pi h tau)).
    n_mesh = m_idx.shape[0]
    n_harm = m_fourier.shape[1]
    base = TWO_PI * m_rate * t
    cb, sb = math.cos(base), math.sin(base)
    for m in range(n_mesh):
        d = 0.0
        dd = 0.0
        for k in range(m_idx.shape[1]):
            d += m_coef[m, k] * q[m_idx[m, k]]
            dd += m_coef[m, k] * v[m_idx[m, k]]
        side = 0 if m < n_mesh // 2 else 1
        # cos and sin of 2 pi (f_m t + phase) by angle addition
        c1 = cb * m_phase[m, 0] - sb * m_phase[m, 1]
        s1 = sb * m_phase[m, 0] + cb * m_phase[m, 1]
        ch, sh = c1, s1
        rel = 1.0
        for h in range(n_harm):
            rel += m_fourier[side, h, 0] * ch + m_fourier[side, h, 1] * sh
            ch, sh = ch * c1 - sh * s1, sh * c1 + ch * s1
        f = m_k[m] * rel * d + m_c[m] * dd
        for k in range(m_idx.shape[1]):
            a[m_idx[m, k]] -= f * m_coef[m, k]
    # Ball contacts (B10, B11): Q = K delta^1.5 in compression only.
    q_max = 0.0
    if b_index.shape[0] > 0:
        n_balls = int(b_params[0])
        stiffness, clearance = b_params[1], b_params[2]
        cage_speed, cage_phase, planet_speed, ball_spin = (b_params[3], b_params[4],
                                                           b_params[5], b_params[6])
        has_fault = faults.shape[0] > 0
        cage = cage_phase + cage_speed * t
        w = work[:n_balls]
        step = TWO_PI / n_balls
        cs, ss = math.cos(step), math.sin(step)
        c0, s0 = math.cos(cage), math.sin(cage)
        for p in range(b_index.shape[0]):
            iz, ie, oz, oe = b_index[p, 0], b_index[p, 1], b_index[p, 2], b_index[p, 3]
            dz = q[iz] - q[oz]
            de = q[ie] - q[oe]
            fz = 0.0
            fe = 0.0
            c, s = c0, s0
            w[:] = 0.0
            if has_fault:
                fault_deflections(faults, p, cage, step, t, planet_speed, ball_spin, w)
            for j in range(n_balls):
                delta = dz * c + de * s - clearance + w[j]
                if delta > 0.0:
                    load = stiffness * delta * math.sqrt(delta)
                    fz += load * c
                    fe += load * s
                    if load > q_max:
                        q_max = load
                c, s = c * cs - s * ss, s * cs + c * ss
            a[iz] -= fz
            a[ie] -= fe
            a[oz] += fz
            a[oe] += fe
    for i in range(n):
        a[i] /= masses[i]
    return q_max


@numba.njit(cache=True)
def rk4(q, v, t0, dt, n_steps, rec_kind, rec_dof, rec_offset, args):
    """Integrate from (q, v) at t0 with n_steps RK4 steps of dt [s], in place.

    ``args`` is the tuple :func:`sim.rhs.rhs_arrays` gives. Records, before
    each step, the velocity (``rec_kind`` 0) or acceleration (1) of coordinate
    ``rec_dof`` plus ``rec_offset``. Returns
    ``(records, status, steps_done)``.
    """
    (k_ptr, k_idx, k_val, c_ptr, c_idx, c_val, force, masses, m_idx, m_coef, m_k, m_c,
     m_phase, m_fourier, m_rate, b_index, b_params, faults, work) = args
    n = q.shape[0]
    n_rec = rec_kind.shape[0]
    out = np.empty((n_rec, n_steps))
    a1, a2, a3, a4 = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    qs, v2, v3, v4 = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    h = 0.5 * dt
    for step in range(n_steps):
        t = t0 + step * dt
        accelerations(t, q, v, a1, k_ptr, k_idx, k_val, c_ptr, c_idx, c_val, force,
                      masses, m_idx, m_coef, m_k, m_c, m_phase, m_fourier, m_rate, b_index,
                      b_params, faults, work)
        for r in range(n_rec):
            i = rec_dof[r]
            out[r, step] = (v[i] if rec_kind[r] == 0 else a1[i]) + rec_offset[r]
        for i in range(n):
            qs[i] = q[i] + h * v[i]
            v2[i] = v[i] + h * a1[i]
        accelerations(t + h, qs, v2, a2, k_ptr, k_idx, k_val, c_ptr, c_idx, c_val, force,
                      masses, m_idx, m_coef, m_k, m_c, m_phase, m_fourier, m_rate, b_index,
                      b_params, faults, work)
        for i in range(n):
            qs[i] = q[i] + h * v2[i]
            v3[i] = v[i] + h * a2[i]
        accelerations(t + h, qs, v3, a3, k_ptr, k_idx, k_val, c_ptr, c_idx, c_val, force,
                      masses, m_idx, m_coef, m_k, m_c, m_phase, m_fourier, m_rate, b_index,
                      b_params, faults, work)
        for i in range(n):
            qs[i] = q[i] + dt * v3[i]
            v4[i] = v[i] + dt * a3[i]
        accelerations(t + dt, qs, v4, a4, k_ptr, k_idx, k_val, c_ptr, c_idx, c_val, force,
                      masses, m_idx, m_coef, m_k, m_c, m_phase, m_fourier, m_rate, b_index,
                      b_params, faults, work)
        for i in range(n):
            q[i] += dt / 6.0 * (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i])
            v[i] += dt / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i])
        if step % CHECK_EVERY == 0:
            for i in range(n):
                if not (math.isfinite(q[i]) and math.isfinite(v[i])):
                    return out, STATUS_NONFINITE, step
    return out, STATUS_OK, n_steps
