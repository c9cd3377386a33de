"""Fault geometry: spall shape and depth, superposition, which planet's bearing is hit."""

import math

import numpy as np
import pytest

import sim
from sim import analysis
from sim.assembly import build_model
from sim.faults import effective_depth
from sim.rhs import fault_deflections, spall_profile


def test_spall_profile_edges_and_flat_bottom():
    half = 0.1
    assert spall_profile(-half, half, 0.2) == 0.0 and spall_profile(half, half, 0.2) == 0.0
    assert spall_profile(0.0, half, 0.2) == 1.0
    # Raised-cosine entry over the first 20 % of the width: half depth at 10 %.
    assert spall_profile(-half + 0.1 * 2 * half, half, 0.2) == pytest.approx(0.5)
    assert spall_profile(-0.99 * half, half, 0.0) == 1.0  # rectangular limit
    x = np.linspace(-half, half, 101)
    p = np.array([spall_profile(v, half, 0.3) for v in x])
    np.testing.assert_allclose(p, p[::-1], atol=1e-12)  # entry mirrors exit


def test_effective_depth_is_capped_by_the_ball_curvature():
    # A ball of radius R spans a spall of width b at a depth R - sqrt(R^2 - b^2/4).
    radius, width = 5.75e-3, 1e-3
    reach = radius - math.sqrt(radius ** 2 - width ** 2 / 4)
    assert reach == pytest.approx(21.76e-6, rel=1e-3)
    assert effective_depth(50e-6, width, 2 * radius) == pytest.approx(reach)
    assert effective_depth(10e-6, width, 2 * radius) == 10e-6


def _deflections(case, t):
    model = build_model(case)
    n_b = case.bearing.n_balls
    w = np.zeros((1, n_b))  # the kernel's arrays lead with the record (one here)
    cage = model.ball_params[4] + model.ball_params[3] * t
    fault_deflections(model.faults[None], 0, 0, cage, 2 * math.pi / n_b, t,
                      model.ball_params[5], model.ball_params[6], t, w)
    return w[0]


def test_faults_on_one_bearing_superpose():
    faults = [sim.Fault("distributed_inner", order=8, amplitude=1e-6),
              sim.Fault("distributed_outer", order=5, amplitude=2e-6),
              sim.Fault("localized_outer", width=2e-3, depth=20e-6),
              sim.Fault("localized_ball", width=1e-3, depth=10e-6, position_deg=0.0)]
    for t in (0.0, 0.0123, 0.31):
        together = _deflections(sim.Case(faults=faults), t)
        alone = sum(_deflections(sim.Case(faults=[f]), t) for f in faults)
        np.testing.assert_allclose(together, alone, atol=1e-15)
    # At t = 0 the outer spall is centred on ball 0 at the load-zone centre, and
    # the ball spall faces the outer race: both reach full depth on ball 0.
    w = _deflections(sim.Case(faults=faults[2:]), 0.0)
    assert w[0] == pytest.approx(-30e-6)
    assert np.all(w[1:] == 0.0)


def test_a_fault_shows_on_its_own_planet_bearing():
    sig = sim.Signal(fs=10240.0, duration=2.0, settle_time=0.3,
                     channels=("carrier_ias", "bearing_accel"))
    case = sim.Case(signal=sig, faults=(sim.Fault("localized_outer", planet=1, width=1e-3,
                                                  depth=20e-6),))
    res = sim.simulate(case)
    accel = res.channels["bearing_accel"]
    assert accel.shape == (3, int(sig.duration * sig.fs))
    freqs = sim.characteristic_frequencies(case.gearbox, case.bearing, case.operating)
    band = (1500.0, 4500.0)  # around the 3 kHz resonance the sprung mass carries
    level = []
    for p in range(3):
        f, env = analysis.envelope_spectrum(accel[p], sig.fs, band)
        level.append(analysis.line_level(f, env, freqs.bpfo)[0])
    # The others feel it through the meshes and the carrier, some 18 dB weaker.
    assert level[1] > 20 * max(level[0], level[2])
