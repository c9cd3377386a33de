"""Schema 2.1's kinematics: angles that follow the shaft, a ball spin that slips with its
cage, start angles of each record's own, each planet bearing its own K and c.

References: schema 2.0's kernel's records (``tests/data/schema2_0_golden.npz``, made at
commit 53107e1 before these switches existed: with them off the records are those);
order tracking's sharpening of shaft-locked lines (Randall, *Vibration-based Condition
Monitoring*, 2011, sec. 3.6: a line tied to the shaft's angle is sharp in the order
domain and smeared in time under a wandering speed); Woodward's theorem for the slip's
line width (as in tests/sim/test_effects.py); the uniform distribution of each start
angle (a Kolmogorov-Smirnov test).
"""

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import scipy.signal
import scipy.stats

import sim
from sim import analysis
from sim.assembly import build_model
from sim.encoder import Encoder, measure
from tests.rounding import FORCE_ULPS, SPEED_ULPS, assert_within_rounding, bearing_accel_scale
from tests.sim.test_effects import _line_width

GOLDEN = np.load(Path(__file__).resolve().parents[1] / "data" / "schema2_0_golden.npz")
# A unit at about ISO 1328 class 6 and IT6 pins: its mesh line stands clear in the IAS.
UNIT = replace(sim.Gearbox(), pin_error_tangential=(10e-6, -5e-6, 0.0),
               eccentricity_sun=10e-6, eccentricity_planets=(10e-6, 8e-6, 12e-6),
               eccentricity_planet_phases_deg=(0.0, 120.0, 200.0), eccentricity_ring=15e-6)
WANDER = dict(speed_noise_rms=0.001, load_fluctuation_rms=0.02)


@pytest.mark.parametrize("name", ["healthy", "compound"])
def test_with_the_new_switches_off_the_records_are_schema_2_0_s(name):
    case = sim.Case.from_dict(json.loads(str(GOLDEN[f"{name}_case"])))
    fx = case.effects
    assert fx.slip_rms and fx.gravity and fx.speed_noise_rms  # schema 2.0's effects, on
    assert not (fx.shaft_kinematics or fx.ball_spin_slip or fx.start_phases)
    result = sim.simulate(case)
    assert_within_rounding(result.carrier_ias, GOLDEN[f"{name}_carrier_ias"],
                           np.max(np.abs(GOLDEN[f"{name}_carrier_ias"])), SPEED_ULPS, name)
    assert_within_rounding(result.channels["bearing_accel"], GOLDEN[f"{name}_bearing_accel"],
                           bearing_accel_scale(result), FORCE_ULPS, name)


def _mesh_line(f, p, centre, half):
    """The line at ``centre``: its rms width about its centroid within ``half`` (short of
    the carrier-order sidebands), the background (median of the bins 2 to 4 ``half``
    away) removed, as a fraction of ``centre``; and its peak over that background [dB]."""
    distance = np.abs(f - centre)
    near, ring = distance <= half, (distance > 2 * half) & (distance <= 4 * half)
    background = np.median(p[ring])
    q = np.clip(p[near] - background, 0, None)
    mean = np.sum(f[near] * q) / np.sum(q)
    width = math.sqrt(np.sum((f[near] - mean) ** 2 * q) / np.sum(q))
    return width / centre, 10 * np.log10(p[near].max() / background)


def _mesh_lines(effects):
    """The mesh line of the measured IAS in its time and its order spectrum, each the
    mean of three records' spectra (8 s each)."""
    signal = sim.Signal(fs=5120.0, duration=8.0, settle_time=0.5)
    time_p, order_p = [], []
    for seed in (1, 2, 3):
        case = sim.Case(signal=signal, gearbox=UNIT, effects=replace(effects, seed=seed))
        ias = sim.simulate(case).carrier_ias
        speed = measure(ias, signal.fs, Encoder.typical(), rng=seed).ias
        f, p = analysis.power_spectrum(speed - speed.mean(), signal.fs)
        o, po = analysis.order_spectrum(speed - speed.mean(), speed, signal.fs, 512)
        time_p.append(p)
        order_p.append(po[:o.size])
    model = build_model(case)
    carrier = model.carrier_speed / (2 * math.pi)
    order = model.mesh_rate / carrier
    return (_mesh_line(f, np.mean(time_p, axis=0), model.mesh_rate, 0.45 * carrier),
            _mesh_line(o, np.mean(order_p, axis=0), order, 0.45))


def test_with_the_kinematics_on_the_shaft_order_tracking_sharpens_the_mesh_line():
    """Speed noise and load fluctuation make the carrier wander. Tied to its angle, the
    mesh line is narrower and higher in the order spectrum than in the time spectrum, and
    order tracked it is within 1.2 times its width without any wander."""
    (time_w, time_db), (order_w, order_db) = _mesh_lines(
        sim.Effects(shaft_kinematics=True, **WANDER))
    _, (still_w, _) = _mesh_lines(sim.Effects(shaft_kinematics=True))
    assert order_w < time_w and order_db > time_db + 3.0, (order_w, time_w, order_db, time_db)
    assert order_w <= 1.2 * still_w, (order_w, still_w)


def test_a_ball_spall_s_lines_widen_with_the_cage_s_slip_as_woodward_says():
    """A ball spins by rolling on its races, carried by its cage: when the cage slips
    by s (rms) its spin does, and the k-th line of the ball spall is frequency-modulated
    by k f0 s, as a race spall's is (tests/sim/test_effects.py); with the spin on its
    kinematic rate (schema 2.0) the line stays narrower (the cage's slip still moves the
    balls through the load zone)."""
    slip = 0.02
    signal = sim.Signal(fs=2560.0, duration=8.0, settle_time=0.5)
    spall = sim.Fault("localized_ball", width=1e-3, depth=20e-6)
    case = sim.Case(signal=signal, faults=(spall,))
    f0 = sim.characteristic_frequencies(case.gearbox, case.bearing,
                                        case.operating).for_fault("localized_ball")
    spectra = {}
    for spin_slip in (True, False):
        ps = []
        for seed in (1, 2, 3):
            fx = sim.Effects(seed=seed, slip_rms=slip, slip_bandwidth=0.5,
                             ball_spin_slip=spin_slip)
            f, p = analysis.envelope_spectrum(sim.simulate(replace(case, effects=fx))
                                              .carrier_ias, signal.fs)
            ps.append(p)
        spectra[spin_slip] = np.mean(ps, axis=0)
    for k in (1, 2):  # the lines that stand clear of the background in 8 s records
        expected = slip * k * f0
        width = _line_width(f, spectra[True], k * f0, expected)[0]
        kinematic = _line_width(f, spectra[False], k * f0, expected)[0]
        assert expected / 2 <= width <= 2 * expected, (k, width, expected)
        assert kinematic < width / 1.5, (k, kinematic, width)


def test_two_healthy_records_of_one_unit_start_at_unrelated_angles():
    """Start phases on: the mesh cycle, the cages and the carrier against gravity differ
    from record to record, so two records of one unit at one condition are uncorrelated
    at zero lag; off, every record starts alike and two records are one."""
    signal = sim.Signal(fs=5120.0, duration=1.0, settle_time=0.3)
    case = sim.Case(signal=signal, gearbox=UNIT)

    def fluctuation(seed, start):
        fx = sim.Effects(seed=seed, gravity=True, start_phases=start)
        x = sim.simulate(replace(case, effects=fx)).carrier_ias
        return x - x.mean()

    # Above 20 Hz: below it the speed loop's start from the statics (5 Hz) is alike in
    # every record, whatever its angles.
    high_pass = scipy.signal.butter(4, 20.0, "highpass", fs=signal.fs, output="sos")
    a, b = (scipy.signal.sosfiltfilt(high_pass, fluctuation(s, True)) for s in (1, 2))
    assert abs(np.corrcoef(a, b)[0, 1]) < 0.3
    np.testing.assert_array_equal(fluctuation(1, False), fluctuation(2, False))
    models = [build_model(replace(case, effects=sim.Effects(seed=s, start_phases=True)))
              for s in (1, 2)]
    assert not np.allclose(models[0].mesh_phase, models[1].mesh_phase)
    cages = [m.effects.planet_bearings[:, 2] for m in models]
    assert np.all(np.abs(np.angle(np.exp(1j * (cages[0] - cages[1])))) > 1e-3)


def test_each_start_angle_is_uniform_and_the_inner_spall_stays_at_the_load_zone():
    faults = (sim.Fault("distributed_outer", order=5, amplitude=1e-6),
              sim.Fault("localized_inner", width=1e-3, depth=1e-5),
              sim.Fault("localized_outer", width=1e-3, depth=1e-5))
    case = sim.Case(faults=faults)
    fixed = build_model(case).faults[:, 4]
    draws = []
    for seed in range(200):
        fx = sim.Effects(seed=seed, start_phases=True)
        start = sim.effects.start_angles(replace(case, effects=fx))
        places = build_model(replace(case, effects=fx)).faults[:, 4]
        assert places[1] == fixed[1]  # the inner race's spall: placed from the load zone
        draws.append([start.carrier / (2 * math.pi), start.mesh, start.cages[0] / (2 * math.pi),
                      start.sun / (2 * math.pi), ((places[0] - fixed[0]) / (2 * math.pi)),
                      ((places[2] - fixed[2]) / (2 * math.pi))])
    for column in np.array(draws).T:
        assert scipy.stats.kstest(column, "uniform").pvalue > 1e-3


def test_a_fault_alone_starts_where_it_starts_in_the_compound():
    """The start places are keyed on the fault's identity: its single run, which the
    contribution labels compare with, sees the same fault."""
    inner = sim.Fault("distributed_inner", order=8, amplitude=2e-6)
    outer = sim.Fault("localized_outer", width=1e-3, depth=1e-5)
    case = sim.Case(faults=(inner, outer), effects=sim.Effects(seed=5, start_phases=True))
    compound = build_model(case).faults
    alone = build_model(case.with_faults(outer)).faults
    np.testing.assert_array_equal(alone[0], compound[1])


def test_each_planet_bearing_its_own_clearance_and_stiffness():
    """A planet bearing given the shared values is the shared bearing bit for bit; a
    looser one carries its load on fewer balls (a larger peak ball load), and only its
    own planet's bearing changes at the statics' level."""
    signal = sim.Signal(fs=10240.0, duration=0.05, settle_time=0.05)
    case = sim.Case(signal=signal)
    br = case.bearing
    same = replace(case, gearbox=replace(case.gearbox, bearing_clearances=(br.clearance,) * 3,
                                         bearing_contact_stiffnesses=(br.contact_stiffness,) * 3))
    np.testing.assert_array_equal(sim.simulate(same).carrier_ias, sim.simulate(case).carrier_ias)
    loose = replace(case, gearbox=replace(case.gearbox,
                                          bearing_clearances=(br.clearance, 4 * br.clearance,
                                                              br.clearance)))
    model = build_model(case)

    def gaps(c):  # each bearing's inner race off its outer race at the statics [m]
        q = sim.simulate(c).static_state
        return np.array([math.hypot(q[iz] - q[oz], q[ie] - q[oe])
                         for iz, ie, oz, oe in model.bearing_index])

    grown = gaps(loose) - gaps(case)
    # Under the same load the balls deflect as much: the race moves by the added gap.
    assert grown[1] == pytest.approx(3 * br.clearance, rel=0.1)
    assert np.all(np.abs(grown[[0, 2]]) < 0.1 * 3 * br.clearance)


@pytest.mark.parametrize("name", ["clearances", "contact_stiffnesses"])
def test_a_per_planet_list_of_the_wrong_length_or_range_is_refused(name):
    good = {"clearances": 5e-6, "contact_stiffnesses": 1e10}[name]
    with pytest.raises(sim.ParameterError, match=f"gearbox.bearing_{name}.*one value per planet"):
        sim.Gearbox(**{f"bearing_{name}": (good, good)})
    with pytest.raises(sim.ParameterError, match=f"gearbox.bearing_{name}"):
        sim.Gearbox(**{f"bearing_{name}": (good, -good, good)})
