"""The IMEX step (:mod:`sim.imex`) for many records at once.

:func:`batch_imex` is :func:`sim.imex.imex` over the lanes of :mod:`sim.batch`: the same
stages, the same Newton step per planet, the same corrections, in the same order, each
record's right-hand side from :func:`sim.batch_rhs.batch_accelerations`. A batched
record therefore equals the one :func:`sim.simulate` gives with
``signal.integrator="imex"``, bit for bit (``tests/sim/test_imex.py``).
:func:`imex_lanes` stacks the runs' :func:`sim.imex.imex_arrays`: the race coordinates
are the structure's, the blocks and the couplings each record's (a coupling a record
lacks is 0 in its lane).
"""

from __future__ import annotations

import numba
import numpy as np

from .batch_rhs import SCRATCH_ROWS, batch_accelerations
from .imex import A_EXPLICIT, A_IMPLICIT, GAMMA, NODES, WEIGHTS
from .stepping import CHECK_EVERY, mark_nonfinite


def imex_lanes(runs) -> tuple:
    """The runs' :func:`sim.imex.imex_arrays` stacked along a last axis of records."""
    race, is_race = runs[0].imex[0], runs[0].imex[1]
    lanes = lambda values: np.ascontiguousarray(np.stack(values, axis=-1))  # noqa: E731
    out = [race, is_race, lanes([r.imex[2] for r in runs]), lanes([r.imex[3] for r in runs])]
    for first in (4, 7):
        pairs = sorted({(int(row), int(col)) for r in runs
                        for row, col in zip(r.imex[first], r.imex[first + 1], strict=True)})
        where = {pair: e for e, pair in enumerate(pairs)}
        values = np.zeros((len(pairs), len(runs)))
        for b, r in enumerate(runs):
            for row, col, x in zip(r.imex[first], r.imex[first + 1], r.imex[first + 2],
                                   strict=True):
                values[where[(int(row), int(col))], b] = x
        out += [np.array([p[0] for p in pairs], np.int64),
                np.array([p[1] for p in pairs], np.int64), values]
    return tuple(out)


@numba.njit(cache=True, inline="always")
def _factor4_lanes(m, f):
    """:func:`sim.imex._factor4` for ``(4, 4, B)`` systems ``m``, the same operations in
    the same order, the records innermost (where the compiler vectorises); ``f`` is
    scratch ``(B,)``."""
    B = m.shape[2]
    for col in range(4):
        for r in range(col + 1, 4):
            for b in range(B):
                f[b] = m[r, col, b] / m[col, col, b]
            for c in range(col + 1, 4):
                for b in range(B):
                    m[r, c, b] -= f[b] * m[col, c, b]
            for b in range(B):
                m[r, col, b] = f[b]


@numba.njit(cache=True, inline="always")
def _substitute4_lanes(m, x):
    """:func:`sim.imex._substitute4` for ``(4, 4, B)`` factors ``m`` and right-hand sides
    ``x (4, B)``, in place, the same operations in the same order."""
    B = x.shape[1]
    for col in range(4):
        for r in range(col + 1, 4):
            for b in range(B):
                x[r, b] -= m[r, col, b] * x[col, b]
    for r in range(3, -1, -1):
        for c in range(r + 1, 4):
            for b in range(B):
                x[r, b] -= m[r, c, b] * x[c, b]
        for b in range(B):
            x[r, b] = x[r, b] / m[r, r, b]


@numba.njit(cache=True)
def batch_imex(Q, V, t0, dt, n_steps, rec_kind, rec_dof, rec_offset, arrays, lanes, newton):
    """:func:`sim.imex.imex` for B records at once, in place.

    ``arrays`` is :func:`sim.batch.stack`'s tuple, ``lanes`` :func:`imex_lanes`'. Returns
    ``(records (n_recorders, n_steps, B), status (B,), steps_done (B,))`` as
    :func:`sim.batch.batch_rk4` does.
    """
    (force, masses, k_ptr, k_idx, k_val, c_ptr, c_idx, c_val, m_idx, m_coef, m_k, m_c,
     m_phase, m_fourier, m_rate, b_index, b_params, faults, fault_start, fault_ball,
     on_planet, fx) = arrays
    race, is_race, k_block, c_block, kr, kc, kv, cr, cc, cv = lanes
    n, B = Q.shape
    n_p = race.shape[0]
    n_rec = rec_kind.shape[0]
    out = np.empty((n_rec, n_steps, B))
    WT = np.zeros((int(b_params[0, 0]), B))
    X = np.zeros((SCRATCH_ROWS, B))
    fq, fv = np.zeros((4, n, B)), np.zeros((4, n, B))
    QS, VT = np.empty((n, B)), np.empty((n, B))  # the stage's positions; a sum's scratch
    aq, av = np.empty((n_p, 4, B)), np.empty((n_p, 4, B))
    stiff = np.zeros((n_p, 3, B))
    lu, rhs, f = np.empty((n_p, 4, 4, B)), np.empty((4, B)), np.empty(B)
    dq = np.zeros((4 * n_p, B))
    status = np.zeros(B, dtype=np.int64)
    done = np.full(B, n_steps, dtype=np.int64)
    gdt = GAMMA * dt
    inv = 1.0 / gdt
    # What the step leaves constant, once (as sim.imex.imex, record by record)
    jac0 = np.empty((n_p, 4, 4, B))
    for b in range(B):
        for p in range(n_p):
            for a in range(4):
                for c in range(4):
                    jac0[p, a, c, b] = k_block[p, a, c, b] + c_block[p, a, c, b] * inv
                jac0[p, a, a, b] += masses[race[p, a], b] * inv * inv
    k_coef = np.empty((kr.shape[0], B))
    for e in range(kr.shape[0]):
        for b in range(B):
            k_coef[e, b] = kv[e, b] / masses[kr[e], b]
    c_coef = np.empty((cr.shape[0], B))
    for e in range(cr.shape[0]):
        for b in range(B):
            c_coef[e, b] = cv[e, b] * inv / masses[cr[e], b]
    # dt times each row's tableau entry (the races' implicit, the others' explicit),
    # spread over the records: the stages' sums then run branch-free over flat lanes
    weight = np.empty((4, 4, n * B))
    for s in range(4):
        for j in range(4):
            for i in range(n):
                w = dt * (A_IMPLICIT[s, j] if is_race[i] else A_EXPLICIT[s, j])
                for b in range(B):
                    weight[s, j, i * B + b] = w
    q_flat, v_flat = Q.reshape(n * B), V.reshape(n * B)
    qs_flat, vt_flat = QS.reshape(n * B), VT.reshape(n * B)
    fq_flat, fv_flat = fq.reshape((4, n * B)), fv.reshape((4, n * B))
    for step in range(n_steps):
        t = t0 + step * dt
        for s in range(4):
            # The stage's velocities and accelerations are written where the later stages
            # and the step's sum read them (fq[s], fv[s]), its positions into QS; over the
            # flat (n, B) lanes, each row with its part's weights.
            Vs, As, vs_flat = fq[s], fv[s], fq_flat[s]
            for k in range(n * B):
                qs_flat[k], vs_flat[k] = q_flat[k], v_flat[k]
            for j in range(s):
                for k in range(n * B):
                    qs_flat[k] += weight[s, j, k] * fq_flat[j, k]
                    vs_flat[k] += weight[s, j, k] * fv_flat[j, k]
            ts = t + NODES[s] * dt
            if s == 0:
                batch_accelerations(ts, QS, Vs, As, WT, X, force, masses, k_ptr, k_idx,
                                    k_val, c_ptr, c_idx, c_val, m_idx, m_coef, m_k, m_c,
                                    m_phase, m_fourier, m_rate, b_index, b_params, faults,
                                    fault_start, fault_ball, on_planet, fx, None)
                for r in range(n_rec):
                    i = rec_dof[r]
                    for b in range(B):
                        out[r, step, b] = (V[i, b] if rec_kind[r] == 0 else As[i, b]) \
                            + rec_offset[r, b]
            else:
                for p in range(n_p):
                    for k in range(4):
                        i = race[p, k]
                        for b in range(B):
                            aq[p, k, b], av[p, k, b] = QS[i, b], Vs[i, b]
                            QS[i, b] = QS[i, b] + gdt * Vs[i, b]
                dq[:, :] = 0.0
                for it in range(newton):
                    # The Jacobian is the step's: the balls' tangent stiffness and the
                    # factors at its first implicit stage, kept for the later ones
                    fresh = s == 1 and it == 0
                    if fresh:
                        stiff[:, :, :] = 0.0
                        batch_accelerations(ts, QS, Vs, As, WT, X, force, masses, k_ptr,
                                            k_idx, k_val, c_ptr, c_idx, c_val, m_idx, m_coef,
                                            m_k, m_c, m_phase, m_fourier, m_rate, b_index,
                                            b_params, faults, fault_start, fault_ball,
                                            on_planet, fx, stiff)
                    else:
                        batch_accelerations(ts, QS, Vs, As, WT, X, force, masses, k_ptr,
                                            k_idx, k_val, c_ptr, c_idx, c_val, m_idx, m_coef,
                                            m_k, m_c, m_phase, m_fourier, m_rate, b_index,
                                            b_params, faults, fault_start, fault_ball,
                                            on_planet, fx, None)
                    if it > 0:
                        dq[:, :] = 0.0
                    for p in range(n_p):  # each planet's Newton step, over the records
                        for a in range(4):
                            i = race[p, a]
                            for b in range(B):
                                rhs[a, b] = masses[i, b] * (As[i, b]
                                                            - (Vs[i, b] - av[p, a, b]) * inv)
                        if fresh:
                            jac = lu[p]
                            for a in range(4):
                                for c in range(4):
                                    for b in range(B):
                                        jac[a, c, b] = jac0[p, a, c, b]
                            for a0, sign_a in ((0, 1.0), (2, -1.0)):
                                for b0, sign_b in ((0, 1.0), (2, -1.0)):
                                    sg = sign_a * sign_b
                                    for b in range(B):
                                        jac[a0, b0, b] += sg * stiff[p, 0, b]
                                        jac[a0, b0 + 1, b] += sg * stiff[p, 1, b]
                                        jac[a0 + 1, b0, b] += sg * stiff[p, 1, b]
                                        jac[a0 + 1, b0 + 1, b] += sg * stiff[p, 2, b]
                            _factor4_lanes(jac, f)
                        _substitute4_lanes(lu[p], rhs)
                        for a in range(4):
                            i = race[p, a]
                            for b in range(B):
                                QS[i, b] += rhs[a, b]
                                Vs[i, b] += rhs[a, b] * inv
                                dq[4 * p + a, b] += rhs[a, b]
                for e in range(kr.shape[0]):
                    for b in range(B):
                        As[kr[e], b] -= k_coef[e, b] * dq[kc[e], b]
                for e in range(cr.shape[0]):
                    for b in range(B):
                        As[cr[e], b] -= c_coef[e, b] * dq[cc[e], b]
                for p in range(n_p):
                    for k in range(4):
                        i = race[p, k]
                        for b in range(B):
                            As[i, b] = (Vs[i, b] - av[p, k, b]) * inv
        for k in range(n * B):
            qs_flat[k], vt_flat[k] = 0.0, 0.0
        for s in range(4):
            for k in range(n * B):
                qs_flat[k] += WEIGHTS[s] * fq_flat[s, k]
                vt_flat[k] += WEIGHTS[s] * fv_flat[s, k]
        for k in range(n * B):
            q_flat[k] += dt * qs_flat[k]
            v_flat[k] += dt * vt_flat[k]
        if step % CHECK_EVERY == 0:
            mark_nonfinite(Q, V, status, done, step)
    return out, status, done
