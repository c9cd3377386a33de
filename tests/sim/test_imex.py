"""sim.imex: the IMEX step (the races implicit) against today's RK4, its convergence under
step halving, its refusals, and its pieces (the tableau, the 4 x 4 solve, the blocks).

References: classical RK4's stability polynomial and the order conditions of a
third-order Runge-Kutta method; numpy.linalg.solve; the assembled model's dense
stiffness and damping; :func:`sim.simulate` with ``integrator="rk4"`` at its default
step, the reference path.
"""

from dataclasses import replace

import numba
import numpy as np
import pytest
import scipy.signal

import sim
from sim import imex
from sim.batch_imex import _factor4_lanes, _substitute4_lanes
from sim.integrate import prepare

COMPOUND = (sim.Fault("localized_outer", planet=0, width=1e-3, depth=20e-6),
            sim.Fault("distributed_inner", planet=0, order=8, amplitude=2e-6))


def _imex(case: sim.Case, **signal) -> sim.Case:
    return replace(case, signal=replace(case.signal, integrator="imex", **signal))


def _lines_and_rms(ref, test, fs, top=12):
    """The largest level difference [dB] over the reference's ``top`` strongest Welch
    lines, and the relative difference of the vibratory RMS."""
    f, p_ref = scipy.signal.welch(ref - ref.mean(), fs, nperseg=2048)
    _, p_test = scipy.signal.welch(test - test.mean(), fs, nperseg=2048)
    peaks, _ = scipy.signal.find_peaks(10 * np.log10(p_ref), prominence=6.0)
    best = peaks[np.argsort(-p_ref[peaks])[:top]]
    db = np.abs(10 * np.log10(p_test[best] / p_ref[best]))
    return float(db.max()), float(np.std(test) / np.std(ref) - 1)


def test_the_tableau_is_third_order_with_rk4_s_explicit_stability():
    """Both parts meet the order conditions up to third order with the shared weights;
    the explicit part's stability polynomial is RK4's (equal at omega dt = 1.47 and its
    imaginary-axis limit 2.83); the implicit part is L-stable (|R(-1e6)| < 1e-5)."""
    b, c = imex.WEIGHTS, imex.NODES
    for a in (imex.A_EXPLICIT, imex.A_IMPLICIT):
        np.testing.assert_allclose(a.sum(axis=1), c, atol=1e-9)
        assert b.sum() == pytest.approx(1.0, abs=1e-9)
        assert b @ c == pytest.approx(1 / 2, abs=1e-9)
        assert b @ c ** 2 == pytest.approx(1 / 3, abs=1e-9)
        assert b @ a @ c == pytest.approx(1 / 6, abs=1e-9)

    def r(z, a):
        return 1 + z * b @ np.linalg.solve(np.eye(4) - z * a, np.ones(4))

    for y in (1.47, 2.8):
        z = 1j * y
        rk4 = 1 + z + z ** 2 / 2 + z ** 3 / 6 + z ** 4 / 24
        assert abs(r(z, imex.A_EXPLICIT)) == pytest.approx(abs(rk4), abs=1e-8)
    assert abs(r(1j * 2.84, imex.A_EXPLICIT)) > 1.0
    assert abs(r(-1e6, imex.A_IMPLICIT)) < 1e-5


@numba.njit
def _solve_copy(m, b):
    m, b = m.copy(), b.copy()
    imex._factor4(m)
    imex._substitute4(m, b)
    return b


@numba.njit
def _solve_lanes(m, b, f):
    _factor4_lanes(m, f)
    _substitute4_lanes(m, b)


def test_the_4_by_4_solve_is_numpy_s():
    """On matrices like the races' Jacobian (a symmetric positive definite part, a small
    skew part like the rotating frame's), the factors without pivots solve as numpy's
    solve does, and solve a second right-hand side too; the batched version's lanes are
    the same numbers."""
    rng = np.random.default_rng(0)
    lanes_m, lanes_b, expected = [], [], []
    for _ in range(20):
        a = rng.standard_normal((4, 4))
        skew = 0.01 * rng.standard_normal((4, 4))
        m = a @ a.T + 0.1 * np.eye(4) + skew - skew.T
        b = rng.standard_normal(4)
        lanes_m.append(m)
        lanes_b.append(b)
        expected.append(_solve_copy(m, b))
        np.testing.assert_allclose(expected[-1], np.linalg.solve(m, b), rtol=1e-9,
                                   atol=1e-12)
    factors = np.array(lanes_m[0])
    imex._factor4(factors)
    for b in lanes_b[1:4]:  # the same factors, kept for later stages' right-hand sides
        x = b.copy()
        imex._substitute4(factors, x)
        np.testing.assert_allclose(x, np.linalg.solve(lanes_m[0], b), rtol=1e-9, atol=1e-12)
    m, b = np.stack(lanes_m, axis=-1), np.stack(lanes_b, axis=-1)
    _solve_lanes(m, b, np.empty(b.shape[1]))
    np.testing.assert_array_equal(b.T, np.array(expected))


def test_the_race_blocks_are_the_assembled_matrices():
    """The races' blocks and couplings are the dense stiffness and damping's entries."""
    run = prepare(sim.Case())
    model = run.model
    race, is_race, kb, cb, kr, kc, kv, cr, cc, cv = imex.imex_arrays(model, run.args)
    n = model.n_dof
    import scipy.sparse

    k = scipy.sparse.csr_matrix((run.args[2], run.args[1], run.args[0]), shape=(n, n)).toarray()
    c = scipy.sparse.csr_matrix((run.args[5], run.args[4], run.args[3]), shape=(n, n)).toarray()
    for p in range(race.shape[0]):
        np.testing.assert_array_equal(kb[p], k[np.ix_(race[p], race[p])])
        np.testing.assert_array_equal(cb[p], c[np.ix_(race[p], race[p])])
    flat = race.ravel()
    dense_k = np.zeros((n, flat.size))
    np.add.at(dense_k, (kr, kc), kv)
    np.testing.assert_array_equal(dense_k[~is_race], k[np.ix_(~is_race, flat)])
    dense_c = np.zeros((n, flat.size))
    np.add.at(dense_c, (cr, cc), cv)
    np.testing.assert_array_equal(dense_c[~is_race], c[np.ix_(~is_race, flat)])
    assert sorted(flat) == sorted(np.flatnonzero(is_race))


@pytest.mark.parametrize("faults", [(), COMPOUND], ids=["healthy", "compound"])
def test_imex_keeps_the_record_of_rk4(faults):
    """0.6 s of the default gearbox, healthy and an outer spall with an inner waviness:
    the IMEX step (3 steps a sample, 65 us, against RK4's 10) gives the carrier IAS's
    vibratory RMS within 1 % and its 12 strongest lines within 0.2 dB (issue 42's
    equality; experiments/step_imex.py measured 0.11 % and 0.024 dB on 1 s)."""
    case = sim.Case(faults=faults, signal=sim.Signal(duration=0.6))
    ref = sim.simulate(case)
    out = sim.simulate(_imex(case))
    assert out.step == pytest.approx(1 / (5120 * 3))
    assert ref.step == pytest.approx(1 / (5120 * 10))
    lines_db, rms = _lines_and_rms(ref.carrier_ias, out.carrier_ias, ref.fs)
    assert abs(rms) < 0.01
    assert lines_db < 0.2


def test_imex_converges_under_step_halving():
    """Against RK4 at a quarter of its default step (the converged record), the IMEX
    record's error falls at least 4 times from 3 to 6 steps a sample (third order: 8), and
    at 6 is under 1e-3 of the vibratory RMS."""
    case = sim.Case(faults=COMPOUND, signal=sim.Signal(duration=0.3))
    ref = sim.simulate(case, step=1 / (5120 * 40)).carrier_ias
    vib = np.std(ref)
    errors = []
    for q in (3, 6):
        out = sim.simulate(_imex(case, imex_max_step=1 / (5120 * q) * 1.0000001))
        assert out.step == pytest.approx(1 / (5120 * q))
        errors.append(np.sqrt(np.mean((out.carrier_ias - ref) ** 2)) / vib)
    assert errors[1] < errors[0] / 4
    assert errors[1] < 1e-3


def test_a_step_past_the_explicit_margin_is_refused_before_any_integration():
    case = _imex(sim.Case(signal=sim.Signal(duration=0.1)), imex_max_step=1.5e-4)
    with pytest.raises(sim.ParameterError, match=r"signal.integrator = 'imex' refused: the "
                       r"explicit part's fastest mode, 3\d\d\d Hz, .*signal.imex_max_step"):
        sim.simulate(case)


def test_races_too_soft_to_follow_the_gearbox_are_refused():
    """Pins 20 times softer bring the races' modes down to the gearbox's: refused."""
    case = sim.Case(signal=sim.Signal(duration=0.1))
    soft = replace(case, bearing=replace(case.bearing,
                                         pin_stiffness=case.bearing.pin_stiffness / 20))
    sim.simulate(soft)  # RK4 runs it
    with pytest.raises(sim.ParameterError, match="races' slowest mode"):
        sim.simulate(_imex(soft))


def test_races_just_inside_the_separation_rule_keep_the_record():
    """Pins twice as soft bring the races' slowest mode to 2.58 times the explicit part's
    fastest, just inside the rule's 2.5: accepted, and the record is RK4's (lines within
    0.2 dB, RMS within 1 %) on the compound."""
    case = sim.Case(faults=COMPOUND, signal=sim.Signal(duration=0.6))
    soft = replace(case, bearing=replace(case.bearing,
                                         pin_stiffness=case.bearing.pin_stiffness / 2))
    run = prepare(_imex(soft))
    assert imex.imex_refusal(run.model, run.q0, run.dt) is None
    ref = sim.simulate(soft)
    lines_db, rms = _lines_and_rms(ref.carrier_ias, sim.simulate(_imex(soft)).carrier_ias,
                                   ref.fs)
    assert abs(rms) < 0.01
    assert lines_db < 0.2


def test_a_bad_integrator_is_refused_naming_the_field():
    with pytest.raises(sim.ParameterError, match=r"signal.integrator = 'euler' is invalid: "
                       r"accepted one of \('rk4', 'imex'\)"):
        sim.Signal(integrator="euler")
    with pytest.raises(sim.ParameterError, match="signal.imex_max_step"):
        sim.Signal(imex_max_step=0.0)
    with pytest.raises(sim.ParameterError, match="nonlinear bearing model"):
        sim.simulate(_imex(sim.Case(signal=sim.Signal(duration=0.1))),
                     bearing_model="linear")


EVERY_EFFECT = sim.Effects(seed=3, slip_rms=0.01, ball_spacing_rms_deg=0.5,
                           ball_waviness_phases=True, ball_waviness_spread=0.1, gravity=True,
                           mesh_contact_loss=True, load_fluctuation_rms=0.02,
                           speed_noise_rms=0.001)


@pytest.mark.slow  # compiles the batched IMEX kernel: about 70 s on a cold numba cache
def test_batched_imex_records_are_the_lone_ones_bit_for_bit():
    """A batch mixing healthy, compound and single-fault cases, another operating point,
    every schema-2 effect on, and an RK4 case among them: each record equals
    sim.simulate's, bit for bit (the RK4 case integrated apart, by RK4)."""
    from sim.batch import simulate_batch

    sig = sim.Signal(duration=0.2, integrator="imex")
    cases = [sim.Case(signal=sig), sim.Case(faults=COMPOUND, signal=sig),
             sim.Case(faults=COMPOUND[:1], signal=sig),
             sim.Case(signal=sig, operating=sim.Operating(input_speed_rpm=800.0,
                                                          load_torque=100.0)),
             sim.Case(faults=COMPOUND, signal=sig, effects=EVERY_EFFECT),
             sim.Case(signal=sig, effects=replace(EVERY_EFFECT, seed=4)),
             sim.Case(faults=COMPOUND, signal=replace(sig, integrator="rk4"))]
    batched = simulate_batch(cases)
    for case, result in zip(cases, batched, strict=True):
        np.testing.assert_array_equal(result.carrier_ias, sim.simulate(case).carrier_ias)
        assert result.step == pytest.approx(1 / (5120 * (3 if case.signal.integrator
                                                          == "imex" else 10)))


def test_imex_keeps_the_record_with_every_effect_on():
    """Every schema-2 effect on (slip, balls off even spacing with their own waviness,
    gravity, contact loss, load and speed noise), the compound fault: RMS within 1 %,
    lines within 0.2 dB of RK4's record."""
    case = sim.Case(faults=COMPOUND, effects=EVERY_EFFECT, signal=sim.Signal(duration=0.6))
    ref = sim.simulate(case)
    lines_db, rms = _lines_and_rms(ref.carrier_ias, sim.simulate(_imex(case)).carrier_ias,
                                   ref.fs)
    assert abs(rms) < 0.01
    assert lines_db < 0.2


def test_a_slack_planet_at_the_static_start_does_not_refuse_the_step():
    """The schema-2.1 benchmark's units with seed 2027, record 6722's healthy reference
    (1200 rpm, 100 N m): with the races held, a planet whose meshes are slack at the
    static start has a slow mode of negative stiffness. It bounds no explicit step, and the
    IMEX check used to raise on it (solve_modes' refusal of a negative eigenvalue), failing
    the run; the step is now judged on the magnitude of the fastest mode."""
    from pathlib import Path

    import scipy.linalg
    from hydra import compose, initialize_config_dir

    from datasets.schema import load_config
    from datasets.worker import plan_record
    from sim.imex import race_coordinates
    from sim.integrate import prepare
    from sim.rhs import rhs_arrays, without_faults
    from sim.static import jacobian

    configs = Path(__file__).resolve().parents[2] / "configs"
    with initialize_config_dir(config_dir=str(configs), version_base="1.3"):
        cfg = compose(config_name="generate", overrides=[
            "dataset=benchmark_schema2_1", "dataset.seed=2027", "executor=serial"])
    case = plan_record(load_config(cfg), 6722).runs["reference"]
    run = prepare(case, starts={})
    assert run.imex is not None  # the IMEX step, not refused
    model = run.model
    k, _ = jacobian(model, 0.0, run.q0, args=without_faults(rhs_arrays(model)))
    k = k - model.frame_stiffness
    held = np.ones(model.n_dof, bool)
    held[race_coordinates(model).ravel()] = False
    w2 = scipy.linalg.eigh(0.5 * (k + k.T)[np.ix_(held, held)],
                           np.diag(np.asarray(model.masses)[held]))[0]
    # the premise: one slow mode of negative stiffness, far below the fastest mode
    assert (w2 < 0).sum() == 1 and -w2.min() < 0.05 * w2.max()
