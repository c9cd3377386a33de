"""Many records per kernel call: the batched integrator.

:func:`simulate_batch` advances B cases of one structure together (the same numbers of
coordinates, planets and balls, the same step and span, the same effects switched on;
any parameters, faults and random realisations), the batch index the innermost loop of
every operation so that the compiler can put B records in one vector register. Each
record's arithmetic is the single-record kernel's (:func:`sim.rhs.accelerations`,
:func:`sim.integrate.rk4`) operation for operation, so a batched record equals the
record :func:`sim.simulate` gives, bit for bit; ``tests/sim/test_batch.py`` holds them
equal for mixed batches.

What differs between the records of a batch is stacked along the last axis:

- the linear operator on the union of the records' sparsity patterns (an entry a record
  lacks is 0 there: subtracting 0 times a coordinate changes nothing);
- the meshes' rows, stiffness, damping, phases and Fourier coefficients;
- each bearing's parameters (stiffness, clearance, speeds, the cage's start);
- the faults, padded to the batch's largest count with rows on no planet (planet -1),
  which every bearing skips;
- the effects' tables and per-ball terms.

A record whose state turns non-finite is reported (its :class:`sim.SimulationError`
in its place of the returned list) and does not touch the others: each lane's arithmetic
is its own. Cases of several structures are grouped, and a group larger than
``max_batch`` or than the memory left allows (:func:`batch_bytes`) is split; the order of
the results is the order of the cases.
"""

from __future__ import annotations

import math
import os
from collections import defaultdict

import numba
import numpy as np

from .integrate import failure, finish, prepare
from .rhs import (
    FLAG_BALL_TERMS,
    FLAG_CONTACT_LOSS,
    FLAG_DRIVE,
    FLAG_OWN_BEARINGS,
    FLAG_SHAFT_ANGLE,
    FLAG_SPIN_SLIP,
    TWO_PI,
    fault_deflections,
    fault_deflections_per_ball,
    flat_arrays,
)
from .stepping import CHECK_EVERY, STATUS_NONFINITE, STATUS_OK, combine, stage_state, stage_time

MAX_BATCH = 16
"""Records advanced together at most, by default."""
MEMORY_FRACTION = 0.5
"""Share of the memory left that one batch may take."""


def available_memory() -> int | None:
    """The memory left on this machine [bytes] (``MemAvailable``), None where unknown."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def batch_bytes(runs) -> int:
    """What integrating these runs together takes [bytes], to within a few percent.

    The recordings at every step (the largest part), the drive tables, the stacked
    arrays and the state, for the batch as one.
    """
    size = 0
    for run in runs:
        n_rec = run.recorders[0].size
        drive = run.model.effects.drive.values
        size += 8 * (n_rec * run.n_steps + drive.size + 12 * run.model.n_dof)
        size += sum(getattr(a, "nbytes", 8) for a in flat_arrays(run.args, run.model))
    return size


def structure(run) -> tuple:
    """What the runs of one batch must share: shapes, the step, the switches, the rows."""
    model = run.model
    args = flat_arrays(run.args, model)
    fx = model.effects
    drive = fx.drive
    return (model.n_dof, model.bearing_model, int(model.ball_params[0]),
            args[19].tobytes(),  # effect switches
            model.mesh_rows.shape, model.mesh_fourier.shape, model.bearing_index.tobytes(),
            run.dt, run.n_steps, run.decimation, run.n_settle, run.n_keep,
            run.recorders[0].tobytes(), run.recorders[1].tobytes(), tuple(run.layout),
            drive.values.shape, float(drive.rate), drive.forces[:, :2].tobytes(),
            drive.slip.tobytes(), int(drive.gravity), drive.mesh.tobytes())


def _union_csr(matrices, n):
    """One CSR pattern for several sparse matrices, and each one's values on it."""
    pattern = sum(abs(m) for m in matrices).tocsr()
    pattern.sort_indices()
    ptr, idx = pattern.indptr.astype(np.int64), pattern.indices.astype(np.int64)
    values = np.zeros((idx.size, len(matrices)))
    for b, m in enumerate(matrices):
        m = m.tocsr()
        for i in range(n):
            cols = idx[ptr[i]:ptr[i + 1]]
            row = m[[i], :].toarray()[0]
            values[ptr[i]:ptr[i + 1], b] = row[cols]
    return ptr, idx, values


def stack(runs) -> tuple:
    """The arrays of :func:`batch_accelerations` for runs of one :func:`structure`."""
    models = [run.model for run in runs]
    n = models[0].n_dof
    B = len(runs)
    stiff = [m.linear[:, :n] for m in models]
    damp = [m.linear[:, n:] for m in models]
    k_ptr, k_idx, k_val = _union_csr(stiff, n)
    c_ptr, c_idx, c_val = _union_csr(damp, n)
    rows = sum(np.abs(m.mesh_rows) for m in models)
    width = max(int((rows != 0).sum(axis=1).max()), 1) if rows.size else 1
    m_idx = np.zeros((rows.shape[0], width), dtype=np.int64)
    m_coef = np.zeros((rows.shape[0], width, B))
    for r in range(rows.shape[0]):
        nz = np.flatnonzero(rows[r])
        m_idx[r, :nz.size] = nz
        for b, m in enumerate(models):
            m_coef[r, :nz.size, b] = m.mesh_rows[r, nz]

    def lanes(values):
        return np.ascontiguousarray(np.stack(values, axis=-1))

    single = [flat_arrays(run.args, run.model) for run in runs]
    n_faults = max(a[17].shape[1] for a in single)
    n_balls = int(models[0].ball_params[0])
    faults = np.zeros((B, n_faults, 8))
    faults[:, :, 1] = -1.0  # padding: on no planet
    fault_start = np.zeros((B, n_faults, 2))
    fault_start[:, :, 0] = 1.0
    fault_ball = np.zeros((B, n_faults, n_balls, 2))
    fault_ball[:, :, :, 0] = 1.0
    on_planet = np.zeros((models[0].bearing_index.shape[0], B), dtype=np.bool_)
    for b, a in enumerate(single):  # one record's each (they lead with the record)
        k = a[17].shape[1]
        faults[b, :k] = a[17][0]
        fault_start[b, :k] = a[-2][0]
        fault_ball[b, :k] = a[-1][0]
        for planet in a[17][0, :, 1].astype(np.int64):
            if planet < on_planet.shape[0]:
                on_planet[planet, b] = True
    gravity_dof = np.unique(np.concatenate([a[27] for a in single])).astype(np.int64)
    gravity = np.zeros((2, gravity_dof.size, B))
    for b, a in enumerate(single):
        where = np.searchsorted(gravity_dof, a[27])
        gravity[:, where, b] = a[28]
    first = single[0]
    return (lanes([m.force for m in models]), lanes([m.masses for m in models]),
            k_ptr, k_idx, k_val, c_ptr, c_idx, c_val, m_idx, m_coef,
            lanes([a[10] for a in single]), lanes([a[11] for a in single]),
            lanes([a[12] for a in single]), lanes([a[13] for a in single]),
            np.array([a[14] for a in single]), first[15], lanes([a[16] for a in single]),
            faults, fault_start, fault_ball, on_planet,
            (first[19], lanes([a[20] for a in single]), first[21], first[22], first[23],
             lanes([a[24] for a in single]), first[25], first[26], gravity_dof, gravity,
             first[29], np.ascontiguousarray(np.concatenate([a[30] for a in single])),
             lanes([a[31] for a in single]), lanes([a[32] for a in single]),
             lanes([a[33] for a in single]), lanes([a[34] for a in single]),
             lanes([a[35] for a in single]), np.array([a[36] for a in single])))


@numba.njit(cache=True, inline="always")
def _row(drive, row, i, frac, b):
    """Row ``row`` of record b's drive table between samples i and i + 1."""
    return drive[row, i, b] + frac * (drive[row, i + 1, b] - drive[row, i, b])


@numba.njit(cache=True, inline="always")
def _row_at(drive, row, at, frac, b):
    """:func:`_row` at record b's own sample ``at[b]`` (a float holding an integer)."""
    i = int(at[b])
    return drive[row, i, b] + frac[b] * (drive[row, i + 1, b] - drive[row, i, b])


SCRATCH_ROWS = 26
"""Rows of :func:`batch_accelerations`' per-record scratch (one vector each)."""


@numba.njit(cache=True, _nrt=False)  # no reference counting: see sim.rhs.accelerations
def batch_accelerations(t, Q, V, A, WT, X, force, masses, k_ptr, k_idx, k_val, c_ptr,
                        c_idx, c_val, m_idx, m_coef, m_k, m_c, m_phase, m_fourier, m_rate,
                        b_index, b_params, faults, fault_start, fault_ball, on_planet, fx):
    """:func:`sim.rhs.accelerations` for B records at once: ``A[:, b]`` from ``Q[:, b]``.

    Every array holds its records along the last axis (``faults`` and the per-ball
    terms along the first, as one record's rows are read together). Scratch: ``WT``
    ``(n_balls, B)`` for the faults' terms, ``X`` ``(SCRATCH_ROWS, B)``. Only the parts
    that differ from record to record in kind (the trigonometry of each record's angles,
    its faults) run record by record; the rest runs over the records in the innermost
    loop, where the compiler vectorises it. ``fx`` holds the effects' arrays (in
    :func:`sim.rhs.effect_arrays`' order, without the per-ball fault terms): one
    tuple keeps a call under 30 arguments (see :mod:`sim.rhs`).
    """
    (flags, drive, drive_rate, force_row, force_dof, force_gain, slip_row, gravity_row,
     gravity_dof, gravity, mesh_row, ball_offsets, first_cos, first_sin, step_cos,
     step_sin, bearings, inv_speed) = fx
    n, B = Q.shape
    has_drive = flags[FLAG_DRIVE] != 0
    contact_loss = flags[FLAG_CONTACT_LOSS] != 0
    ball_terms = flags[FLAG_BALL_TERMS] != 0
    shaft = flags[FLAG_SHAFT_ANGLE]
    spin_slip = flags[FLAG_SPIN_SLIP] != 0
    own_bearings = flags[FLAG_OWN_BEARINGS] != 0
    cb, sb, c0, s0, cage = X[0], X[1], X[2], X[3], X[4]
    d, dd, c1, s1, ch, sh, rel, fm = X[5], X[6], X[7], X[8], X[9], X[10], X[11], X[12]
    cc, ss_, dz, de, fz, fe = X[13], X[14], X[15], X[16], X[17], X[18]
    tk, ki, kfrac, ts = X[22], X[23], X[24], X[25]
    di, dfrac = 0, 0.0
    if has_drive:
        x = t * drive_rate
        di = min(max(int(math.floor(x)), 0), drive.shape[1] - 2)
        dfrac = min(max(x - di, 0.0), 1.0)
    for b in range(B):  # each record's kinematic time (sim.rhs.accelerations)
        tk[b] = t + Q[shaft, b] * inv_speed[b] if shaft >= 0 else t
        if has_drive and shaft >= 0:  # the rows of angles, read at tk
            x = tk[b] * drive_rate
            k = min(max(int(math.floor(x)), 0), drive.shape[1] - 2)
            ki[b], kfrac[b] = k, min(max(x - k, 0.0), 1.0)
    for b in range(B):  # each record's own angles: the mesh cycle, the cage
        base = TWO_PI * m_rate[b] * tk[b]
        cb[b], sb[b] = math.cos(base), math.sin(base)
        cage[b] = b_params[4, b] + b_params[3, b] * tk[b]
        c0[b], s0[b] = math.cos(cage[b]), math.sin(cage[b])
    for i in range(n):
        for b in range(B):
            A[i, b] = force[i, b]
        for k in range(k_ptr[i], k_ptr[i + 1]):
            j = k_idx[k]
            for b in range(B):
                A[i, b] -= k_val[k, b] * Q[j, b]
        for k in range(c_ptr[i], c_ptr[i + 1]):
            j = c_idx[k]
            for b in range(B):
                A[i, b] -= c_val[k, b] * V[j, b]
    if has_drive:
        for r in range(force_row.shape[0]):
            i, row = force_dof[r], force_row[r]
            for b in range(B):
                A[i, b] += force_gain[r, b] * _row(drive, row, di, dfrac, b)
        if gravity_row >= 0:
            cg, sg = X[19], X[20]
            for b in range(B):
                if shaft >= 0:
                    cg[b] = _row_at(drive, gravity_row, ki, kfrac, b)
                    sg[b] = _row_at(drive, gravity_row + 1, ki, kfrac, b)
                else:
                    cg[b] = _row(drive, gravity_row, di, dfrac, b)
                    sg[b] = _row(drive, gravity_row + 1, di, dfrac, b)
            for k in range(gravity_dof.shape[0]):
                i = gravity_dof[k]
                for b in range(B):
                    A[i, b] += gravity[0, k, b] * cg[b] + gravity[1, k, b] * sg[b]
    n_mesh = m_idx.shape[0]
    n_harm = m_fourier.shape[1]
    for m in range(n_mesh):
        for b in range(B):
            d[b] = 0.0
            dd[b] = 0.0
        for k in range(m_idx.shape[1]):
            j = m_idx[m, k]
            for b in range(B):
                d[b] += m_coef[m, k, b] * Q[j, b]
                dd[b] += m_coef[m, k, b] * V[j, b]
        if has_drive and mesh_row[m] >= 0 and shaft >= 0:
            for b in range(B):
                d[b] += _row_at(drive, mesh_row[m], ki, kfrac, b)
                dd[b] += _row_at(drive, mesh_row[m] + 1, ki, kfrac, b)
        elif has_drive and mesh_row[m] >= 0:
            for b in range(B):
                d[b] += _row(drive, mesh_row[m], di, dfrac, b)
                dd[b] += _row(drive, mesh_row[m] + 1, di, dfrac, b)
        side = 0 if m < n_mesh // 2 else 1
        for b in range(B):
            c1[b] = cb[b] * m_phase[m, 0, b] - sb[b] * m_phase[m, 1, b]
            s1[b] = sb[b] * m_phase[m, 0, b] + cb[b] * m_phase[m, 1, b]
            ch[b], sh[b] = c1[b], s1[b]
            rel[b] = 1.0
        for h in range(n_harm):
            for b in range(B):
                rel[b] += m_fourier[side, h, 0, b] * ch[b] + m_fourier[side, h, 1, b] * sh[b]
                ch[b], sh[b] = ch[b] * c1[b] - sh[b] * s1[b], sh[b] * c1[b] + ch[b] * s1[b]
        for b in range(B):
            fm[b] = m_k[m, b] * rel[b] * d[b] + m_c[m, b] * dd[b]
            if contact_loss and fm[b] < 0.0:
                fm[b] = 0.0
        for k in range(m_idx.shape[1]):
            j = m_idx[m, k]
            for b in range(B):
                A[j, b] -= fm[b] * m_coef[m, k, b]
    if b_index.shape[0] > 0:
        n_balls = WT.shape[0]
        step = TWO_PI / n_balls
        cs, ss = math.cos(step), math.sin(step)
        Wb = WT.T  # the fault terms as (record, ball), written where the balls read them
        cp = X[21]
        for p in range(b_index.shape[0]):
            iz, ie, oz, oe = b_index[p, 0], b_index[p, 1], b_index[p, 2], b_index[p, 3]
            for b in range(B):  # the cage's place: its own start, turned by its slip
                cp[b] = cage[b]
                cc[b], ss_[b] = c0[b], s0[b]
                ts[b] = tk[b]
            if own_bearings:
                for b in range(B):
                    cp[b] += bearings[p, 2, b]
                    c, s = cc[b], ss_[b]
                    cc[b] = c * bearings[p, 3, b] - s * bearings[p, 4, b]
                    ss_[b] = s * bearings[p, 3, b] + c * bearings[p, 4, b]
            if has_drive and slip_row[p] >= 0:
                r = slip_row[p]
                for b in range(B):
                    xi = _row(drive, r, di, dfrac, b)
                    if spin_slip:
                        ts[b] = tk[b] + xi / b_params[3, b]
                    cp[b] += xi
                    cx, sx = _row(drive, r + 1, di, dfrac, b), _row(drive, r + 2, di, dfrac, b)
                    c, s = cc[b], ss_[b]
                    cc[b], ss_[b] = c * cx - s * sx, s * cx + c * sx
            for j in range(n_balls):
                for b in range(B):
                    WT[j, b] = 0.0
            for b in range(B):  # record by record: each one's faults on this bearing
                if not on_planet[p, b]:
                    continue
                if not ball_terms:
                    fault_deflections(faults, b, p, cp[b], step, tk[b], b_params[5, b],
                                      b_params[6, b], ts[b], Wb)
                else:
                    fault_deflections_per_ball(faults, fault_start, fault_ball, b, p,
                                               ball_offsets, cp[b], step, tk[b],
                                               b_params[5, b], b_params[6, b], ts[b], Wb)
            if ball_terms:
                for b in range(B):
                    c, s = cc[b], ss_[b]
                    cc[b] = c * first_cos[p, b] - s * first_sin[p, b]
                    ss_[b] = s * first_cos[p, b] + c * first_sin[p, b]
            for b in range(B):
                dz[b] = Q[iz, b] - Q[oz, b]
                de[b] = Q[ie, b] - Q[oe, b]
                fz[b] = 0.0
                fe[b] = 0.0
            for j in range(n_balls):  # the balls, over the records
                for b in range(B):
                    cj, sj = cc[b], ss_[b]
                    if ball_terms:
                        cc[b] = cj * step_cos[p, j, b] - sj * step_sin[p, j, b]
                        ss_[b] = sj * step_cos[p, j, b] + cj * step_sin[p, j, b]
                    else:
                        cc[b] = cj * cs - sj * ss
                        ss_[b] = sj * cs + cj * ss
                    delta = dz[b] * cj + de[b] * sj - bearings[p, 1, b] + WT[j, b]
                    # In compression only: a ball out of contact adds 0 (exactly).
                    positive = delta if delta > 0.0 else 0.0
                    load = bearings[p, 0, b] * positive * math.sqrt(positive)
                    fz[b] += load * cj
                    fe[b] += load * sj
            for b in range(B):
                A[iz, b] -= fz[b]
                A[ie, b] -= fe[b]
                A[oz, b] += fz[b]
                A[oe, b] += fe[b]
    for i in range(n):
        for b in range(B):
            A[i, b] /= masses[i, b]


@numba.njit(cache=True)
def batch_rk4(Q, V, t0, dt, n_steps, rec_kind, rec_dof, rec_offset, arrays):
    """:func:`sim.integrate.rk4` for B records at once, in place.

    ``rec_offset`` is ``(n_recorders, B)``. Returns ``(records (n_recorders, n_steps,
    B), status (B,), steps_done (B,))``: a record whose state turned non-finite
    gets :data:`STATUS_NONFINITE` and the step it was found at; the others go on.
    (The records are ``(n_recorders, n_steps, B)`` in memory, a step's side by side.)
    The step is :mod:`sim.stepping`'s on the ``(n, B)`` lanes seen as one vector; the
    loop is its own for the batch's recording and its per-record check of the state.
    """
    (force, masses, k_ptr, k_idx, k_val, c_ptr, c_idx, c_val, m_idx, m_coef, m_k, m_c,
     m_phase, m_fourier, m_rate, b_index, b_params, faults, fault_start, fault_ball,
     on_planet, fx) = arrays
    n, B = Q.shape
    n_rec = rec_kind.shape[0]
    out = np.empty((n_rec, n_steps, B))  # a step's records side by side
    WT = np.zeros((int(b_params[0, 0]), B))  # each record's balls' fault terms
    X = np.zeros((SCRATCH_ROWS, B))
    KV, KA, QS = np.empty((4, n, B)), np.empty((4, n, B)), np.empty((n, B))
    # The same memory as flat vectors, for the step's arithmetic.
    q, v, qs = Q.reshape(n * B), V.reshape(n * B), QS.reshape(n * B)
    kv, ka = KV.reshape((4, n * B)), KA.reshape((4, n * B))
    status = np.zeros(B, dtype=np.int64)
    done = np.full(B, n_steps, dtype=np.int64)
    for step in range(n_steps):
        t = t0 + step * dt
        for s in range(4):
            stage_state(s, q, v, kv, ka, qs, dt)
            batch_accelerations(stage_time(s, t, dt), QS, KV[s], KA[s], WT, X, force, masses,
                                k_ptr, k_idx, k_val, c_ptr, c_idx, c_val, m_idx, m_coef, m_k,
                                m_c, m_phase, m_fourier, m_rate, b_index, b_params, faults,
                                fault_start, fault_ball, on_planet, fx)
        for r in range(n_rec):
            i = rec_dof[r]
            for b in range(B):
                out[r, step, b] = (V[i, b] if rec_kind[r] == 0 else KA[0, i, b]) \
                    + rec_offset[r, b]
        combine(q, v, kv, ka, dt)
        if step % CHECK_EVERY == 0:
            for b in range(B):
                if status[b] != STATUS_OK:
                    continue
                for i in range(n):
                    if not (math.isfinite(Q[i, b]) and math.isfinite(V[i, b])):
                        status[b] = STATUS_NONFINITE
                        done[b] = step
                        break
    return out, status, done


def _integrate(runs) -> list:
    """Integrate runs of one structure together; each run's result or its error."""
    arrays = stack(runs)
    Q = np.ascontiguousarray(np.stack([run.q0 for run in runs], axis=-1))
    V = np.zeros_like(Q)
    kinds, dofs, _ = runs[0].recorders
    offsets = np.ascontiguousarray(np.stack([run.recorders[2] for run in runs], axis=-1))
    raw, status, done = batch_rk4(Q, V, 0.0, runs[0].dt, runs[0].n_steps, kinds, dofs,
                                  offsets, arrays)
    return [failure(run, int(done[b])) if status[b] != STATUS_OK
            else finish(run, np.ascontiguousarray(raw[:, :, b])) for b, run in enumerate(runs)]


def simulate_batch(cases, *, step: float | None = None, max_batch: int = MAX_BATCH,
                   memory_bytes: int | None = None) -> list:
    """Simulate many cases, those of one structure in batches; results in case order.

    Parameters
    ----------
    cases : sequence of sim.Case
        Any cases; those of one :func:`structure` are integrated together.
    step : float, optional
        Integrator step [s] for every case (see :func:`sim.simulate`).
    max_batch : int
        Records advanced together at most (>= 1).
    memory_bytes : int, optional
        What one batch may take [bytes]; by default :data:`MEMORY_FRACTION` of the
        memory left (:func:`available_memory`). A batch above it is split; a single
        record above it is refused before any integration.

    Returns
    -------
    list
        Per case, its :class:`sim.SimulationResult`, or the :class:`sim.SimulationError`
        of a record whose state turned non-finite (the others unaffected).

    Raises
    ------
    MemoryError
        If one record alone needs more than ``memory_bytes``.
    """
    if not (isinstance(max_batch, int) and max_batch >= 1):
        raise ValueError(f"max_batch = {max_batch!r}: accepted an integer >= 1")
    starts: dict = {}  # a compound and its faults alone share one static start
    runs = [prepare(case, step=step, starts=starts) for case in cases]
    if memory_bytes is None:
        left = available_memory()
        memory_bytes = int(MEMORY_FRACTION * left) if left else None
    groups = defaultdict(list)
    for k, run in enumerate(runs):
        groups[structure(run)].append(k)
    out = [None] * len(runs)
    for members in groups.values():
        chunk: list[int] = []
        for k in members:
            if memory_bytes is not None and batch_bytes([runs[k]]) > memory_bytes:
                raise MemoryError(
                    f"case {runs[k].case.name!r} needs {batch_bytes([runs[k]]) / 2**20:.0f} "
                    f"MiB to integrate; {memory_bytes / 2**20:.0f} MiB may be used: "
                    "shorten signal.duration or free memory")
            grown = [runs[i] for i in chunk] + [runs[k]]
            if chunk and (len(grown) > max_batch or (
                    memory_bytes is not None and batch_bytes(grown) > memory_bytes)):
                for i, result in zip(chunk, _integrate([runs[i] for i in chunk]),
                                     strict=True):
                    out[i] = result
                chunk = []
            chunk.append(k)
        if chunk:
            for i, result in zip(chunk, _integrate([runs[i] for i in chunk]), strict=True):
                out[i] = result
    return out
