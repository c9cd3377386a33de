"""Comparing today's records with records stored in the repository, made on another CPU.

A record made on one machine and remade on another is equal to a few units in the last
place (ULP), not bit for bit: the statics' linear solve (OpenBLAS picks its kernels by
CPU), NumPy's SIMD loops and glibc's ``sin``/``cos`` (FMA variants on CPUs that have
it) round a few operations differently. The model is damped, so such a difference
stays at the rounding level of the state instead of growing: measured against
``tests/data/schema1_golden.npz`` on an AMD EPYC (znver3) it is at most 2 ULP of the
carrier's speed and 21 ULP of the forces a bearing's acceleration balances. The bounds
below are a few times that, and some 1e10 times finer than any change of the physics
the tests guard.

Bit-for-bit equality stays where both sides are computed on the same machine in the
same run (effects off against the ideal path, batched against single, serial against
Dask).
"""

from __future__ import annotations

import numpy as np

SPEED_ULPS = 4
"""A speed [rad/s] within this many ULP of the record's largest absolute speed."""
FORCE_ULPS = 64
"""An acceleration within this many ULP of the force per mass it is the balance of."""


def assert_within_rounding(actual, stored, scale, ulps: int, err_msg: str = "") -> None:
    """Assert ``|actual - stored| <= ulps * spacing(scale) + spacing(stored)``.

    ``scale`` is the size of the quantity whose rounding the difference is (the record's
    absolute speed for a vibratory IAS, the sum of the forces for an acceleration):
    a broadcastable array or a scalar, in float64. The second term is one ULP of the
    stored values in their own dtype (float32 storage rounds the float64 record once).
    """
    actual = np.asarray(actual, dtype=np.float64)
    stored = np.asarray(stored)
    bound = ulps * np.spacing(np.abs(np.asarray(scale, dtype=np.float64))) \
        + np.spacing(np.abs(stored)).astype(np.float64)
    diff = np.abs(actual - stored.astype(np.float64))
    bound = np.broadcast_to(bound, diff.shape)
    worst = np.unravel_index(np.argmax(diff - bound), diff.shape)
    assert np.all(diff <= bound), (f"{err_msg} differs beyond rounding: {diff[worst]:.3g} > "
                                   f"{bound[worst]:.3g} at {worst}")


def bearing_accel_scale(result) -> np.ndarray:
    """``(n_planets, 1)`` [m/s^2]: the forces per mass each ``bearing_accel`` balances.

    ``(|f| + |K| |q|) / m`` of the planet bearings' sprung masses at the record's static
    state: a stiff coordinate's acceleration is small against the forces it is the
    balance of, so the state's rounding shows in it at their scale, not at its own.
    """
    from sim.assembly import SPRUNG, build_model

    model = build_model(result.case, "nonlinear")
    stiffness = abs(model.linear[:, :model.n_dof]).tocsr()
    scale = (np.abs(model.force) + stiffness @ np.abs(result.static_state)) / model.masses
    dofs = [model.planet_block(p) + SPRUNG for p in range(result.case.gearbox.n_planets)]
    return scale[dofs, None]
