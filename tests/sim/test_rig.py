"""The bearing test rig (sim.rig): fault lines, resonances, convergence, named rigs, refusals.

References: the fault-frequency calculator (sim.bearing_kinematics, itself held to the
CWRU and MFPT published figures in tests/sim/test_bearing_kinematics.py), the published
CWRU ratios, the single-mode frequency response (peak of accel / force at
f / sqrt(1 - 2 zeta^2)), Woodward's theorem for the slip, and RK4's step halving.
Records are 1 s at 12 kHz (1 Hz resolution) unless said otherwise.
"""

from dataclasses import replace

import numpy as np
import pytest
import scipy.signal

import sim
from sim import analysis
from sim.bearing_kinematics import bearing_kinematics
from sim.rig import Resonance, load_rig, named_rigs, simulate_rig

CWRU = load_rig("cwru_6205_de")
RIG = CWRU.case  # 1797 rpm, 50 N, modes at 3450 and 2800 Hz, fs 12 kHz, 1 s
BAND = (2500.0, 4000.0)  # the envelope's band: both housing modes
DF = 1.0 / RIG.duration  # frequency resolution [Hz]


def _calculator(rig):
    br = rig.bearing
    return bearing_kinematics(br.n_balls, br.ball_diameter, br.pitch_diameter,
                              br.contact_angle_deg, inner_hz=rig.shaft_hz, outer_hz=0.0)


KIN = _calculator(RIG)
FAMILY = {"outer": KIN.bpfo, "inner": KIN.bpfi, "ball": KIN.bsf}


def db(x):
    return 10 * np.log10(x)


@pytest.fixture(scope="module")
def records():
    """The healthy rig and a 0.007 in spall on each part: housing acceleration [m/s^2]."""
    out = {"healthy": simulate_rig(RIG)}
    for part in FAMILY:
        out[part] = simulate_rig(RIG.with_faults(CWRU.fault(f"localized_{part}", "0.007in")))
    return out


@pytest.fixture(scope="module")
def envelopes(records):
    return {name: analysis.envelope_spectrum(r.housing_accel, RIG.fs, band=BAND)
            for name, r in records.items()}


def test_the_calculator_gives_the_published_cwru_ratios():
    # The independent reference of the lines below: the data centre's ratios to the shaft.
    for value, ratio in ((KIN.bpfo, 3.5848), (KIN.bpfi, 5.4152), (KIN.bsf, 4.7135)):
        assert value / RIG.shaft_hz == pytest.approx(ratio, abs=2e-4)
    assert RIG.kinematics() == KIN


def test_an_outer_race_spall_gives_its_strongest_envelope_line_at_bpfo(envelopes):
    f, p = envelopes["outer"]
    sel = (f > 5) & (f < 1000)
    strongest = f[sel][np.argmax(p[sel])]
    assert abs(strongest - KIN.bpfo) <= DF  # found 107.0 Hz, calculator 107.36 Hz
    for k in (2, 3):
        assert analysis.peak_prominence_db(f, p, k * KIN.bpfo) > 20
    # The other families' fundamentals stay far below it (measured > 90 dB).
    for other in ("inner", "ball"):
        assert db(analysis.line_level(f, p, KIN.bpfo)[0]) \
            - db(analysis.line_level(f, p, FAMILY[other])[0]) > 40


def test_an_inner_race_spall_gives_bpfi_with_shaft_rate_sidebands(envelopes):
    f, p = envelopes["inner"]
    fr = RIG.shaft_hz
    near = np.abs(f - KIN.bpfi) <= fr / 2
    assert abs(f[near][np.argmax(p[near])] - KIN.bpfi) <= DF  # found 162.0, calculator 162.19
    # The spall turns with the shaft through the load zone: sidebands at +-f_r and the
    # shaft rate itself (measured prominences 50-65 dB; the BPFO line 40 dB down).
    for side in (-1, 1):
        assert analysis.peak_prominence_db(f, p, KIN.bpfi + side * fr) > 20
    assert abs(analysis.line_level(f, p, fr, tolerance_bins=1)[1] - fr) <= DF
    assert db(analysis.line_level(f, p, KIN.bpfi)[0]) \
        - db(analysis.line_level(f, p, KIN.bpfo)[0]) > 20


def test_a_ball_spall_gives_bsf_with_cage_sidebands(envelopes):
    f, p = envelopes["ball"]
    near = np.abs(f - KIN.bsf) <= KIN.cage / 2
    assert abs(f[near][np.argmax(p[near])] - KIN.bsf) <= DF  # found 141.0, calculator 141.17
    for side in (-1, 1):  # the spall goes round with the cage through the load zone
        assert analysis.peak_prominence_db(f, p, KIN.bsf + side * KIN.cage) > 20
    assert db(analysis.line_level(f, p, KIN.bsf)[0]) \
        - db(analysis.line_level(f, p, KIN.bpfo)[0]) > 10


def test_the_healthy_rig_shows_no_fault_line(envelopes):
    # A healthy, radially loaded bearing is not silent: its balls pass the load zone at
    # BPFO (varying compliance). In the resonance band's envelope that line is measured
    # 57 dB under the outer spall's; at BPFI and BSF there is nothing (over 100 dB down).
    f, p = envelopes["healthy"]
    for part, f0 in FAMILY.items():
        fault_f, fault_p = envelopes[part]
        margin = db(analysis.line_level(fault_f, fault_p, f0)[0]) \
            - db(analysis.line_level(f, p, f0)[0])
        assert margin > 40, (part, margin)


@pytest.mark.parametrize("part, order", [("outer", 9), ("inner", 9), ("ball", 2)])
def test_waviness_raises_its_familys_line_in_the_bearing_force(records, part, order):
    # Order n_b on a race (and 2 on the balls) puts every ball in phase: the ball set's
    # force on the housing carries the family's fundamental (BPFO, BPFI, BSF). Measured
    # over the healthy rig's line: 23.7 dB (outer: the healthy BPFO line is the varying
    # compliance's), 143 dB (inner), 135 dB (ball).
    wavy = simulate_rig(RIG.with_faults(sim.Fault(kind=f"distributed_{part}", order=order,
                                                  amplitude=1e-6)))
    f, p = analysis.power_spectrum(wavy.channels["bearing_force"], RIG.fs)
    fh, ph = analysis.power_spectrum(records["healthy"].channels["bearing_force"], RIG.fs)
    level, at = analysis.line_level(f, p, FAMILY[part])
    assert abs(at - FAMILY[part]) <= DF
    assert db(level) - db(analysis.line_level(fh, ph, FAMILY[part])[0]) > 10


def frf(f, modes):
    """The housing's accelerance |a / F| [1/kg] at f [Hz]: its modes summed."""
    w = 2 * np.pi * np.asarray(f)[..., None]
    wn = 2 * np.pi * np.array([m.frequency for m in modes])
    zeta = np.array([m.damping_ratio for m in modes])
    mass = np.array([m.modal_mass for m in modes])
    return np.abs(np.sum(w ** 2 / (mass * (wn ** 2 - w ** 2 + 2j * zeta * wn * w)), axis=-1))


def test_the_resonances_appear_where_configured(records):
    # The inner-race spall's record: lines every few Hz, so the housing's response is
    # sampled densely. The accelerometer's spectrum peaks inside each mode's half-power
    # band (measured 3433.6 Hz for the 3450 Hz mode, 2753.9 for the 2800 Hz one), and
    # accel / force (H1, Welch, 11.7 Hz bins) peaks where the configured modes' summed
    # accelerance does, within one bin (measured 3480.5 vs 3477.0 Hz, 2777.3 vs
    # 2777.1 Hz: each mode moves the other's peak off f / sqrt(1 - 2 zeta^2)).
    r = records["inner"]
    a, force = r.housing_accel, r.channels["bearing_force"]
    f, paa = scipy.signal.welch(a, fs=RIG.fs, nperseg=1024)
    _, pff = scipy.signal.welch(force, fs=RIG.fs, nperseg=1024)
    _, pfa = scipy.signal.csd(force, a, fs=RIG.fs, nperseg=1024)
    h1 = np.abs(pfa) / pff
    fine = np.arange(1000.0, 5000.0, 0.1)
    analytic = frf(fine, RIG.resonances)
    assert len(RIG.resonances) == 2
    for mode in RIG.resonances:
        fn, zeta = mode.frequency, mode.damping_ratio
        near = np.abs(f - fn) < 300
        peak = f[near][np.argmax(paa[near])]
        assert abs(peak - fn) <= zeta * fn, (fn, peak)
        close = np.abs(fine - fn) < 300
        expected = fine[close][np.argmax(analytic[close])]
        found = f[near][np.argmax(h1[near])]
        assert abs(found - expected) <= f[1], (fn, expected, found)
        assert abs(expected - fn) < zeta * fn  # the configured mode makes that peak


def test_the_record_converges_under_step_halving():
    # 4.9 us (the default), 2.45 us, 1.23 us, the deepest CWRU spall: the change at the
    # first halving is measured 6-7e-4 of the record's rms, and 6-7 times less at the
    # next (RK4 on a piecewise smooth contact law).
    short = replace(RIG, duration=0.25, settle_time=0.05)
    for part in ("outer", "inner"):
        case = short.with_faults(CWRU.fault(f"localized_{part}", "0.021in"))
        runs = [simulate_rig(case, step=case.step / m).housing_accel for m in (1, 2, 4)]
        first = np.sqrt(np.mean((runs[0] - runs[1]) ** 2)) / runs[1].std()
        second = np.sqrt(np.mean((runs[1] - runs[2]) ** 2)) / runs[2].std()
        assert first < 2e-3, (part, first)
        assert second < first / 4, (part, first, second)


def test_slip_widens_the_lines_as_woodward_says():
    # The k-th BPFO line of an outer spall with the cage slipping by s (rms) has an rms
    # width of about k BPFO s (measured 0.78-0.83 of it here; the planet's 0.80-1.05).
    s = 0.02
    case = replace(RIG, duration=2.0, slip_rms=s, slip_bandwidth=10.0, seed=3)
    x = simulate_rig(case.with_faults(CWRU.fault("localized_outer", "0.007in"))).housing_accel
    f, p = analysis.envelope_spectrum(x, case.fs, band=BAND)
    for k in (1, 2, 3):
        f0 = k * KIN.bpfo
        sel = np.abs(f - f0) <= 4 * f0 * s + 3 * case.slip_bandwidth
        centre = np.sum(f[sel] * p[sel]) / np.sum(p[sel])
        width = np.sqrt(np.sum((f[sel] - centre) ** 2 * p[sel]) / np.sum(p[sel]))
        assert abs(centre - f0) < f0 * s
        assert 0.6 < width / (f0 * s) < 1.2, (k, width / (f0 * s))


def test_the_mfpt_rig_at_its_own_rate():
    # fs = 48,828 Hz: 1/fs is no round number of steps' worth, any fs is accepted.
    mfpt = load_rig("mfpt")
    case = replace(mfpt.at("25lbf"), duration=0.5, settle_time=0.05)
    fault = sim.Fault(kind="localized_outer", width=0.5e-3, depth=20e-6)  # size unpublished
    r = simulate_rig(case.with_faults(fault))
    assert r.housing_accel.shape == (round(0.5 * 48828),) and r.fs == 48828.0
    assert abs(r.step * r.fs * case.decimation - 1) < 1e-12
    f, p = analysis.envelope_spectrum(r.housing_accel, r.fs, band=(3500.0, 6000.0))
    sel = (f > 5) & (f < 1000)
    assert abs(f[sel][np.argmax(p[sel])] - 81.125) <= 1 / 0.5  # MFPT's published BPFO


def test_the_static_start_holds_the_load(records):
    r = records["healthy"]
    assert r.channels["bearing_force"].mean() == pytest.approx(RIG.radial_load, rel=1e-3)
    assert r.static_state[0] > RIG.bearing.clearance  # the shaft sits on the balls


def test_the_named_rigs_reuse_the_bearing_registry():
    assert set(named_rigs()) == {"cwru_6205_de", "mfpt"}
    for name in named_rigs():
        rig = load_rig(name)
        assert rig.case.bearing == sim.NAMED_BEARINGS[name].bearing
        assert rig.notes and rig.operating_points
        for point in rig.operating_points:
            rig.at(point["label"])  # every published point builds a valid case
    inch = 0.0254
    sizes = [(s["width"] / inch, s["depth"] / inch) for s in CWRU.fault_sizes]
    assert np.allclose(sizes, [(0.007, 0.011), (0.014, 0.011), (0.021, 0.011)], rtol=1e-12)
    assert [CWRU.at(p).shaft_speed_rpm for p in ("0hp", "1hp", "2hp", "3hp")] == \
        [1797, 1772, 1750, 1730]
    mfpt = load_rig("mfpt")
    assert mfpt.fault_sizes == () and "Not published: the faults' sizes" in mfpt.notes
    assert mfpt.case.radial_load == pytest.approx(270 * 4.4482216, rel=1e-6)
    assert mfpt.at("baseline").fs == 97656
    with pytest.raises(ValueError, match="size"):
        mfpt.fault("localized_outer", "0.007in")
    assert sim.load_rig("mfpt", duration=0.5).case.duration == 0.5
    faulty = CWRU.case.with_faults(CWRU.fault("localized_ball", "0.014in"))
    assert sim.RigCase.from_dict(faulty.to_dict()) == faulty  # a record's parameters rebuild it


@pytest.mark.parametrize("build, field", [
    (lambda: replace(RIG, shaft_speed_rpm=-10.0), "rig.shaft_speed_rpm"),
    (lambda: replace(RIG, radial_load=0.0), "rig.radial_load"),
    (lambda: replace(RIG, shaft_mass=float("nan")), "rig.shaft_mass"),
    (lambda: replace(RIG, fs=0.0), "rig.fs"),
    (lambda: replace(RIG, duration=1e-3), "rig.duration"),
    (lambda: replace(RIG, max_step=1e-3), "rig.max_step"),
    (lambda: replace(RIG, slip_rms=0.2), "rig.slip_rms"),
    (lambda: replace(RIG, slip_bandwidth=RIG.fs), "rig.slip_bandwidth"),
    (lambda: replace(RIG, resonances=()), "rig.resonances"),
    (lambda: replace(RIG, resonances=(Resonance(5e4),)), "rig.resonances.frequency"),
    (lambda: Resonance(3000.0, damping_ratio=1.5), "resonance.damping_ratio"),
    (lambda: Resonance(-1.0), "resonance.frequency"),
    (lambda: Resonance(3000.0, modal_mass=0.0), "resonance.modal_mass"),
    (lambda: RIG.with_faults(sim.Fault(kind="localized_inner", planet=1, width=1e-4,
                                       depth=1e-5)), "planet"),
    (lambda: RIG.with_faults(sim.Fault(kind="localized_ball", width=5e-3, depth=1e-5)),
     "width"),
    (lambda: sim.RigCase.from_dict({"speed": 3}), "unknown fields"),
    (lambda: load_rig("nowhere"), "rig name"),
    (lambda: CWRU.at("9hp"), "operating point"),
    (lambda: simulate_rig(RIG, step=3e-6), "step"),
])
def test_bad_input_is_refused_naming_the_field(build, field):
    with pytest.raises(ValueError, match=field.replace(".", r"\.")) as err:
        build()
    assert "accepted" in str(err.value)
