"""Property tests (issue 30): what holds for every input, checked on inputs Hypothesis draws.

- The characteristic-frequency calculator (:func:`sim.bearing_kinematics.bearing_kinematics`
  for any race speeds, :func:`sim.bearing_frequencies` for the planet bearing,
  :func:`sim.characteristic_frequencies` through the gear train) against the textbook
  (Harris & Kotzalas, *Rolling Bearing Analysis*, ch. 10) written out here, not the
  code's own functions.
- The dataset sampler (:func:`datasets.sampling.draw_record`,
  :func:`datasets.units.unit_parameters`) on configs built by the project's own
  :func:`datasets.schema.load_config`: every draw inside its range, the same draw from
  the same (seed, index).
- The loader's noise (:func:`datasets.features.add_noise`, :class:`IASDataset`): the
  realised SNR within what the sample count allows.

The Hypothesis profile (tests/conftest.py) draws the same examples on every run.
"""

from __future__ import annotations

import copy
import math
from dataclasses import fields, replace

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import sim
from datasets.features import add_noise
from datasets.presets import PAPER_CASES
from datasets.sampling import draw_record, record_seed
from datasets.schema import FaultSpace, load_config
from datasets.torch_dataset import IASDataset
from datasets.units import NO_UNIT, RELATIVE, unit_parameters
from sim.bearing_kinematics import bearing_kinematics, check_geometry
from sim.bearings import NAMED_BEARINGS
from tests.conftest import CONFIG_DIR

# -- the characteristic-frequency calculator --------------------------------------------

FIELDS = ("cage", "ball_spin", "bpfo", "bpfi", "bsf")
RTOL = 1e-9


def close(a: float, b: float, scale: float) -> bool:
    """Equal to rounding: relative 1e-9, or 1e-12 of the size of the inputs."""
    return math.isclose(a, b, rel_tol=RTOL, abs_tol=1e-12 * scale)


@st.composite
def bearings(draw) -> sim.Bearing:
    """A bearing :class:`sim.Bearing` accepts: a named one, or any geometry (balls >= 3
    that fit on the pitch circle, 0 < d < D, 0 <= alpha < 90 deg)."""
    if draw(st.booleans()):
        return NAMED_BEARINGS[draw(st.sampled_from(sorted(NAMED_BEARINGS)))].bearing
    pitch = draw(st.floats(1e-3, 1.0))
    ball = pitch * draw(st.floats(1e-3, 0.86))  # 3 balls fit up to d / D = sin 60 deg
    n_max = math.floor(math.pi / math.asin(ball / pitch))
    return sim.Bearing(n_balls=draw(st.integers(3, min(n_max, 500))), ball_diameter=ball,
                       pitch_diameter=pitch,
                       contact_angle_deg=draw(st.floats(0.0, 90.0, exclude_max=True)))


speeds = st.floats(-1e4, 1e4, allow_subnormal=False)
"""A race speed [Hz], signed (either direction)."""
nonzero_speeds = st.builds(lambda s, f: s * f, st.sampled_from([-1.0, 1.0]),
                           st.floats(1e-3, 1e4))


def gamma(b: sim.Bearing) -> float:
    return b.ball_diameter * math.cos(math.radians(b.contact_angle_deg)) / b.pitch_diameter


def textbook(b: sim.Bearing, f_i: float, f_o: float) -> dict[str, float]:
    """Harris's kinematics of rolling without slip, race speeds signed in one frame.

    The cage goes round at the speed of the ball centre, the mean of the two contact
    points' surface speeds, on the pitch circle: ``f_c = (f_i r_i + f_o r_o) / D`` with
    the contact radii ``r_i, r_o = (D -+ d cos alpha) / 2``. A ball passes a point of a
    race once per cage turn relative to that race, n_b at a time: ``BPFO = n_b
    |f_o - f_c|``, ``BPFI = n_b |f_i - f_c|``. The ball spins about its own axis at
    ``D / (2 d) (1 - gamma^2) |f_i - f_o|`` relative to the cage.
    """
    d, pitch, n = b.ball_diameter, b.pitch_diameter, b.n_balls
    r_i = 0.5 * (pitch - d * math.cos(math.radians(b.contact_angle_deg)))
    r_o = 0.5 * (pitch + d * math.cos(math.radians(b.contact_angle_deg)))
    cage = (f_i * r_i + f_o * r_o) / pitch
    g = gamma(b)
    return {"cage_signed": cage, "cage": abs(cage), "bpfo": n * abs(f_o - cage),
            "bpfi": n * abs(f_i - cage),
            "ball_spin": pitch / (2 * d) * (1 - g * g) * abs(f_i - f_o)}


def kinematics(b: sim.Bearing, f_i: float, f_o: float):
    return bearing_kinematics(b.n_balls, b.ball_diameter, b.pitch_diameter,
                              b.contact_angle_deg, inner_hz=f_i, outer_hz=f_o)


@given(bearings(), speeds, speeds)
def test_ball_pass_frequencies_sum_to_balls_times_the_relative_race_speed(b, f_i, f_o):
    assume(f_i != f_o)
    k = kinematics(b, f_i, f_o)
    scale = b.n_balls * (abs(f_i) + abs(f_o))
    relative = abs(f_i - f_o)
    assert close(k.bpfo + k.bpfi, b.n_balls * relative, scale)
    assert close(k.bpfi - k.bpfo, b.n_balls * gamma(b) * relative, scale)


@given(bearings(), speeds, speeds)
def test_the_calculator_is_the_textbook_at_any_race_speeds(b, f_i, f_o):
    assume(f_i != f_o)
    k, ref = kinematics(b, f_i, f_o), textbook(b, f_i, f_o)
    scale = b.n_balls * (abs(f_i) + abs(f_o)) * max(1.0, b.pitch_diameter / b.ball_diameter)
    for name in ("cage", "bpfo", "bpfi", "ball_spin"):
        assert close(getattr(k, name), ref[name], scale), name
    assert k.bsf == 2 * k.ball_spin  # a spall on one ball strikes a race once per spin, each
    # The orders (reference: the relative race speed) are the geometry's alone.
    g = gamma(b)
    assert k.reference_hz == abs(f_i - f_o)
    assert math.isclose(k.orders["bpfo"], 0.5 * b.n_balls * (1 - g), rel_tol=RTOL)
    assert math.isclose(k.orders["bpfi"], 0.5 * b.n_balls * (1 + g), rel_tol=RTOL)
    assert math.isclose(k.orders["ball_spin"],
                        b.pitch_diameter / (2 * b.ball_diameter) * (1 - g * g), rel_tol=RTOL)


@given(bearings(), speeds, speeds)
def test_the_cage_turns_between_the_races(b, f_i, f_o):
    assume(f_i != f_o)
    cage = kinematics(b, f_i, f_o).cage
    slack = 1e-12 * (abs(f_i) + abs(f_o))
    assert cage <= max(abs(f_i), abs(f_o)) + slack
    if f_i * f_o >= 0:  # same direction: between the two (a race still: below the other)
        assert cage >= min(abs(f_i), abs(f_o)) - slack


def lipschitz(b: sim.Bearing) -> dict[str, float]:
    """Bound on |dF / d(either race speed)| of each frequency F (all piecewise linear)."""
    g = gamma(b)
    spin = b.pitch_diameter / (2 * b.ball_diameter) * (1 - g * g)
    return {"cage": 0.5 * (1 + g), "ball_spin": spin, "bpfo": 0.5 * b.n_balls * (1 - g),
            "bpfi": 0.5 * b.n_balls * (1 + g), "bsf": 2 * spin}


@given(bearings(), nonzero_speeds, st.floats(1e-9, 1e-3), st.sampled_from([-1.0, 1.0]))
def test_a_still_outer_race_is_the_limit_of_a_slowly_turning_one(b, f, small, sign):
    """The rig (shaft in a still housing): Harris's closed forms, and the general formula
    with the outer race turning at eps tends to them, at most linearly in eps."""
    g, n = gamma(b), b.n_balls
    still = kinematics(b, f, 0.0)
    rig = {"cage": 0.5 * abs(f) * (1 - g), "bpfo": 0.5 * n * abs(f) * (1 - g),
           "bpfi": 0.5 * n * abs(f) * (1 + g),
           "ball_spin": b.pitch_diameter / (2 * b.ball_diameter) * abs(f) * (1 - g * g)}
    for name, value in rig.items():
        assert math.isclose(getattr(still, name), value, rel_tol=RTOL), name
    eps = sign * small * abs(f)
    slow = kinematics(b, f, eps)
    for name, bound in lipschitz(b).items():
        gap = abs(getattr(slow, name) - getattr(still, name))
        assert gap <= bound * abs(eps) * (1 + 1e-6) + 1e-12 * getattr(still, name), name


@given(bearings(), nonzero_speeds, st.floats(1e-9, 1e-3), st.sampled_from([-1.0, 1.0]))
def test_a_still_inner_race_is_the_planet_bearing_and_the_limit_of_a_slow_one(b, f, small,
                                                                              sign):
    """The planet bearing (inner race on the carrier pin, outer race with the planet):
    sim.bearing_frequencies is the general calculator with the inner race still, its cage
    relative to the pin (1 + gamma) f / 2, and a slowly turning inner race tends to it."""
    g, n = gamma(b), b.n_balls
    still = kinematics(b, 0.0, f)
    planet = sim.bearing_frequencies(b, f)
    for name in FIELDS:
        assert math.isclose(planet[name], getattr(still, name), rel_tol=RTOL), name
    assert math.isclose(planet["cage"], 0.5 * abs(f) * (1 + g), rel_tol=RTOL)
    assert math.isclose(planet["bpfi"], n * planet["cage"], rel_tol=RTOL)  # n_b cage turns
    assert math.isclose(planet["bpfo"], n * (abs(f) - planet["cage"]), rel_tol=RTOL)
    eps = sign * small * abs(f)
    slow = kinematics(b, eps, f)
    for name, bound in lipschitz(b).items():
        gap = abs(getattr(slow, name) - getattr(still, name))
        assert gap <= bound * abs(eps) * (1 + 1e-6) + 1e-12 * getattr(still, name), name


@given(st.sampled_from(sorted(NAMED_BEARINGS)), nonzero_speeds)
def test_each_named_bearing_turning_as_it_does_where_it_is_used(name, f):
    entry = NAMED_BEARINGS[name]
    races = {"inner": (f, 0.0), "outer": (0.0, f), "both": (f, -0.5 * f)}[entry.turning]
    k, ref = kinematics(entry.bearing, *races), textbook(entry.bearing, *races)
    for field in ("cage", "bpfo", "bpfi", "ball_spin"):
        assert math.isclose(getattr(k, field), ref[field], rel_tol=RTOL), field


@given(st.integers(0, 400), st.floats(1e-5, 1.0), st.floats(1e-5, 1.0),
       st.floats(-10.0, 100.0))
def test_the_calculator_and_sim_bearing_accept_the_same_geometries(n, ball, pitch, angle):
    def accepted(check):
        try:
            check()
        except sim.ParameterError:
            return False
        return True

    assert accepted(lambda: check_geometry(n, ball, pitch, angle)) == accepted(
        lambda: sim.Bearing(n_balls=n, ball_diameter=ball, pitch_diameter=pitch,
                            contact_angle_deg=angle))


@st.composite
def gearboxes(draw) -> sim.Gearbox:
    """A coaxial planetary stage of standard gears: any teeth, any planet count that
    spaces equally and clears (base circles scaled with the teeth)."""
    z_s, z_p = draw(st.integers(8, 80)), draw(st.integers(8, 80))
    z_r = z_s + 2 * z_p
    base = sim.Gearbox()
    c = base.module * math.cos(math.radians(base.pressure_angle_deg))
    valid = []
    for n in range(2, 13):
        try:
            valid.append(replace(base, z_sun=z_s, z_planet=z_p, z_ring=z_r, n_planets=n,
                                 base_diameter_sun=c * z_s, base_diameter_planet=c * z_p,
                                 base_diameter_ring=c * z_r))
        except sim.ParameterError:
            pass
    return draw(st.sampled_from(valid))  # n = 2 always spaces equally and clears


@given(gearboxes(), bearings(), st.floats(10.0, 20000.0))
def test_the_planet_bearing_frequencies_through_the_gear_train(gearbox, b, rpm):
    """Ring held, sun in, carrier out: the carrier from the ring mesh, the planet relative
    to the carrier checked against the sun mesh (Willis), then the bearing's textbook
    frequencies with its inner race on the still pin."""
    freqs = sim.characteristic_frequencies(gearbox, b, sim.Operating(input_speed_rpm=rpm))
    z_s, z_p, z_r = gearbox.z_sun, gearbox.z_planet, gearbox.z_ring
    f_s = rpm / 60.0
    f_c = f_s * z_s / (z_s + z_r)
    assert math.isclose(freqs.carrier, f_c, rel_tol=RTOL)
    # Both meshes roll without slip in the carrier frame: the planet's pitch speed there
    # is the sun's (f_s - f_c) z_s and the ring's f_c z_r, over its teeth.
    assert math.isclose(freqs.planet_relative, (f_s - f_c) * z_s / z_p, rel_tol=RTOL)
    assert math.isclose(freqs.planet_relative, f_c * z_r / z_p, rel_tol=RTOL)
    assert math.isclose(freqs.mesh, (f_s - f_c) * z_s, rel_tol=RTOL)
    ref = textbook(b, 0.0, freqs.planet_relative)
    for name in ("cage", "bpfo", "bpfi", "ball_spin"):
        assert math.isclose(getattr(freqs, name), ref[name], rel_tol=RTOL), name
    assert math.isclose(freqs.bpfo + freqs.bpfi, b.n_balls * freqs.planet_relative,
                        rel_tol=RTOL)
    assert freqs.bsf == 2 * freqs.ball_spin
    for kind in sim.FAULT_KINDS:
        part = sim.parameters.part_of(kind)
        assert freqs.for_fault(kind) == {"inner": freqs.bpfi, "outer": freqs.bpfo,
                                         "ball": freqs.bsf}[part]
    # The signed speeds the model integrates: the same magnitudes, the planet backwards.
    signed = sim.kinematics.signed_speeds(gearbox, b, sim.Operating(input_speed_rpm=rpm))
    assert math.isclose(signed.planet_relative, -2 * math.pi * freqs.planet_relative,
                        rel_tol=RTOL)
    assert math.isclose(signed.cage_relative, -2 * math.pi * freqs.cage, rel_tol=RTOL)
    assert math.isclose(signed.ball_spin, 2 * math.pi * freqs.ball_spin, rel_tol=RTOL)


# -- the dataset sampler ----------------------------------------------------------------

@pytest.fixture(scope="module")
def base_config(tmp_path_factory):
    """The default generator config, composed by Hydra and validated, once."""
    out = tmp_path_factory.mktemp("properties") / "d.h5"
    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
        cfg = compose(config_name="generate", overrides=[f"dataset.output={out}"])
    return load_config(cfg)


def pair(low, high, strategy=st.floats):
    """A range [a, b], low <= a <= b <= high (a == b included: a fixed value)."""
    return st.lists(strategy(low, high), min_size=2, max_size=2).map(sorted)


@st.composite
def fault_spaces(draw) -> dict:
    """A ``dataset.faults`` mapping the schema accepts."""
    kinds = draw(st.lists(st.sampled_from(sim.FAULT_KINDS), min_size=1, unique=True))
    if draw(st.integers(0, 4)) == 0:  # the paper's presets instead
        presets = draw(st.lists(st.sampled_from(["healthy", *PAPER_CASES]), min_size=1,
                                unique=True))
        return {"kinds": kinds, "presets": presets, "n_faults_weights": [1.0]}
    exclude = draw(st.lists(st.lists(st.sampled_from(kinds), min_size=2, max_size=2,
                                     unique=True), max_size=3)) if len(kinds) > 1 else []
    weights = draw(st.lists(st.one_of(st.just(0.0), st.floats(0.01, 10.0)), min_size=1,
                            max_size=len(kinds) + 1))
    largest = FaultSpace(kinds=kinds, n_faults_weights=[1.0],
                         exclude=exclude).largest_allowed()
    weights = [w if n <= largest else 0.0 for n, w in enumerate(weights)]
    if not any(weights):
        weights[draw(st.integers(0, min(largest, len(weights) - 1)))] = 1.0
    kind_weights = draw(st.none() | st.lists(st.floats(0.01, 10.0), min_size=len(kinds),
                                             max_size=len(kinds)))
    planets = draw(st.none() | st.lists(st.integers(0, 2), min_size=1, unique=True))
    return {"kinds": kinds, "n_faults_weights": weights, "kind_weights": kind_weights,
            "planets": planets, "same_bearing": draw(st.booleans()), "exclude": exclude,
            "presets": []}


@st.composite
def config_changes(draw) -> dict:
    """What a sampler test varies in the generator config: any ranges the schema
    accepts, and the nominal gearbox's pin errors and eccentricities (the default
    planet bearing, 3 planets and the dataset signal stay)."""
    faults = draw(fault_spaces())
    lo, hi = draw(pair(1, 40, st.integers))
    drawn = faults["kinds"] if not faults["presets"] else [
        k for name in faults["presets"] for k in PAPER_CASES.get(name, ())]
    if "distributed_ball" in drawn and hi // 2 < (lo + 1) // 2:
        hi = lo + 1  # ball waviness needs an even order in the range
    severity = {"waviness_order": [lo, hi], "waviness_amplitude": draw(pair(1e-9, 1e-4)),
                "spall_width": draw(pair(1e-6, 5e-3)),  # below the 5.75 mm ball radius
                "spall_depth": draw(pair(1e-7, 1e-3)),
                "spall_position_deg": draw(pair(-180.0, 180.0)),
                "spall_edge_fraction": draw(st.floats(0.0, 0.5))}
    relative = {name: draw(st.floats(0.0, 0.95)) for name in RELATIVE}
    absolute = {name: draw(st.floats(0.0, 1e-4)) for name in (
        "pin_error_radial", "pin_error_tangential", "eccentricity_sun",
        "eccentricity_planet", "eccentricity_ring")}
    per_planet = st.lists(st.floats(-1e-4, 1e-4), min_size=3, max_size=3) | st.just([])
    planet_eccentricities = draw(st.integers(0, 1))
    gearbox = {  # the nominal errors the units' tolerances add to
        "pin_error_radial": draw(per_planet), "pin_error_tangential": draw(per_planet),
        "eccentricity_planets": draw(st.lists(st.floats(0.0, 1e-4), min_size=3, max_size=3)
                                     if planet_eccentricities else st.just([])),
        "eccentricity_planet_phases_deg": draw(
            st.lists(st.floats(0.0, 360.0, exclude_max=True), min_size=3, max_size=3)
            if planet_eccentricities else st.just([])),
        **{f"eccentricity_{name}": draw(st.floats(0.0, 1e-4)) for name in ("sun", "ring")},
        **{f"eccentricity_{name}_phase_deg": draw(st.floats(0.0, 360.0, exclude_max=True))
           for name in ("sun", "ring")}}
    return {"gearbox": gearbox,
            "operating": {"input_speed_rpm": draw(pair(10.0, 8000.0)),
                          "load_torque": draw(pair(0.0, 1e5)),
                          "levels": draw(st.integers(0, 6))},
            "seed": draw(st.integers(0, 2 ** 63 - 1)), "units": draw(st.integers(0, 200)),
            "faults": faults, "severity": severity, "tolerances": {**relative, **absolute}}


def configured(base, changes: dict):
    """The base config with the changes, through :func:`load_config` (the real path)."""
    resolved = copy.deepcopy(base.resolved)
    resolved["gearbox"].update(changes["gearbox"])
    resolved["operating"] = changes["operating"]
    for key in ("seed", "units", "faults", "severity", "tolerances"):
        resolved["dataset"][key] = changes[key]
    return load_config(resolved)


indices = st.integers(0, 2 ** 40)


def inside(value, values) -> bool:
    lo, hi = values
    return lo <= value <= hi


@given(config_changes(), indices)
def test_every_draw_lies_inside_its_range(base_config, changes, index):
    config = configured(base_config, changes)
    spec = draw_record(config, index)
    op, space, sev = config.operating, config.dataset.faults, config.dataset.severity
    for name in ("input_speed_rpm", "load_torque"):
        value, values = getattr(spec.operating, name), getattr(op, name)
        assert inside(value, values), (name, value, values)
        if op.levels:  # one of the levels, evenly spaced
            grid = np.linspace(*values, op.levels) if op.levels > 1 else [0.5 * sum(values)]
            assert np.any(np.asarray(grid) == value), (name, value, grid)
    kinds = [f.kind for f in spec.faults]
    assert kinds == sorted(set(kinds), key=sim.FAULT_KINDS.index)  # distinct, in order
    planets = {f.planet for f in spec.faults}
    assert planets <= set(space.planets if space.planets else range(3))
    if space.presets:
        assert tuple(kinds) in {tuple(sorted(PAPER_CASES.get(p, ()), key=sim.FAULT_KINDS.index))
                                for p in space.presets}
        assert len(planets) <= 1
    else:
        assert len(kinds) < len(space.n_faults_weights)
        assert space.n_faults_weights[len(kinds)] > 0, "a number of faults of weight 0"
        assert set(kinds) <= set(space.kinds) and space.allowed(kinds)
        if space.same_bearing:
            assert len(planets) <= 1
    for f in spec.faults:
        if f.distributed:
            assert isinstance(f.order, int) and inside(f.order, sev.waviness_order)
            if f.kind == "distributed_ball":
                assert f.order % 2 == 0
            assert inside(f.amplitude, sev.waviness_amplitude)
        else:
            assert inside(f.width, sev.spall_width)
            assert inside(f.depth, sev.spall_depth)
            assert inside(f.position_deg, sev.spall_position_deg)
            assert f.edge_fraction == sev.spall_edge_fraction
    if config.dataset.units:
        assert 0 <= spec.unit < config.dataset.units
    else:
        assert spec.unit == NO_UNIT
    for name in ("effects_seed", "reference_seed", "encoder_seed", "reference_encoder_seed"):
        assert 0 <= getattr(spec, name) < 2 ** 63  # what sim.Effects.seed accepts
    spec.case(config)  # a valid sim.Case: its unit's parameters, its faults


EPS = np.finfo(float).eps


def eccentricity(magnitude: float, phase_deg: float) -> complex:
    return magnitude * np.exp(1j * math.radians(phase_deg))


@given(config_changes(), st.floats(0.0, 1.0, exclude_max=True))
def test_each_unit_lies_within_the_tolerances_of_the_nominal_gearbox(base_config, changes,
                                                                     where):
    config = configured(base_config, {**changes, "units": max(changes["units"], 1)})
    unit = min(int(where * config.dataset.units), config.dataset.units - 1)
    tol = config.dataset.tolerances
    base = config.base_case()
    nominal = {"gearbox": base.gearbox, "bearing": base.bearing}
    gearbox, bearing = unit_parameters(config, unit)
    drawn = {"gearbox": gearbox, "bearing": bearing}
    varied = {"gearbox": set(), "bearing": set()}
    for group, parameters in RELATIVE.items():
        spread = getattr(tol, group)
        for section, name in parameters:
            varied[section].add(name)
            value, centre = getattr(drawn[section], name), getattr(nominal[section], name)
            if spread == 0:
                assert value == centre, name
            else:  # to rounding: nominal * (1 + spread * U) rounds twice
                assert abs(value - centre) <= (spread * (1 + 1e-12) + 4 * EPS) * abs(centre), \
                    (name, value, centre, spread)
    n = base.gearbox.n_planets
    for name in ("pin_error_radial", "pin_error_tangential"):
        varied["gearbox"].add(name)
        value, centre = getattr(gearbox, name), getattr(base.gearbox, name)
        if getattr(tol, name) == 0:
            assert value == centre, name
        else:
            centre = centre or (0.0,) * n
            assert len(value) == n
            spread = getattr(tol, name)
            assert all(abs(v - c) <= spread * (1 + 1e-12) + 4 * EPS * (abs(c) + spread)
                       for v, c in zip(value, centre, strict=True)), name
    for tolerance, magnitudes, phases in (
            ("eccentricity_sun", "eccentricity_sun", "eccentricity_sun_phase_deg"),
            ("eccentricity_ring", "eccentricity_ring", "eccentricity_ring_phase_deg"),
            ("eccentricity_planet", "eccentricity_planets", "eccentricity_planet_phases_deg")):
        varied["gearbox"].update((magnitudes, phases))
        value = getattr(tol, tolerance)
        got = np.atleast_1d(getattr(gearbox, magnitudes)), np.atleast_1d(getattr(gearbox,
                                                                                  phases))
        if value == 0:
            assert getattr(gearbox, magnitudes) == getattr(base.gearbox, magnitudes)
            assert getattr(gearbox, phases) == getattr(base.gearbox, phases)
            continue
        centre = (np.atleast_1d(getattr(base.gearbox, magnitudes)),
                  np.atleast_1d(getattr(base.gearbox, phases)))
        if tolerance == "eccentricity_planet":
            centre = tuple(c if c.size else np.zeros(n) for c in centre)
            assert got[0].size == n
        moved = [abs(eccentricity(m, p) - eccentricity(m0, p0)) for m, p, m0, p0
                 in zip(*got, *centre, strict=True)]
        # To rounding: the phases go through degrees and back.
        slack = 1e-12 * (float(np.max(centre[0])) + value)
        assert max(moved) <= value * (1 + 1e-9) + slack, tolerance
    for section in ("gearbox", "bearing"):  # nothing else moves (geometry, rig, ...)
        for f in fields(nominal[section]):
            if f.name not in varied[section]:
                assert getattr(drawn[section], f.name) == getattr(nominal[section], f.name), \
                    f.name
    assert (gearbox, bearing) == unit_parameters(config, unit)  # reproducible


@settings(max_examples=40)
@given(config_changes(), indices, st.integers(1, 2 ** 40), st.integers(1, 2 ** 63 - 1))
def test_a_draw_is_reproducible_from_seed_and_index_and_another_differs(
        base_config, changes, index, offset, seed_offset):
    other = index + offset
    config = configured(base_config, changes)
    spec = draw_record(config, index)
    draw_record(config, other)  # what was drawn before does not matter
    assert draw_record(config, index) == spec
    # A worker rebuilds the config from what the file stores: the same record.
    assert draw_record(load_config(copy.deepcopy(config.resolved)), index) == spec
    if config.dataset.units:
        assert unit_parameters(config, spec.unit) == unit_parameters(config, spec.unit)
    # Another index, or another seed, is another record: its seeds are 63 bits of
    # another stream (equal with probability 2^-63), and a continuous range draws anew.
    again = draw_record(config, other)
    assert again.effects_seed != spec.effects_seed
    assert record_seed(config.dataset.seed, index) != record_seed(config.dataset.seed, other)
    lo, hi = config.operating.input_speed_rpm
    if not config.operating.levels and hi - lo > 1e-6 * hi:
        assert again.operating.input_speed_rpm != spec.operating.input_speed_rpm
    other_seed = (config.dataset.seed + seed_offset) % 2 ** 63
    reseeded = replace(config, dataset=replace(config.dataset, seed=other_seed))
    assert draw_record(reseeded, index).effects_seed != spec.effects_seed


# -- the loader's noise -----------------------------------------------------------------

SIGMAS = 6.0
"""The tolerance of a realised SNR, in standard deviations of its estimate."""


def power_tolerance(n: int) -> float:
    """Relative tolerance of a noise power estimated over n samples.

    ``mean(noise^2)`` of n independent N(0, sigma^2) samples is sigma^2 chi^2_n / n:
    mean sigma^2, relative standard deviation sqrt(2 / n). SIGMAS of them: 6 sigma
    over 1024 samples is +-0.27 (+1.0 / -1.3 dB), over 4096 +-0.13 (+0.5 / -0.6 dB).
    """
    return SIGMAS * math.sqrt(2.0 / n)


def fluctuation_power(x) -> float:
    x = np.asarray(x, np.float64)
    return float(np.mean((x - x.mean()) ** 2))


def assert_snr(noise, snr_db: float, power: float) -> None:
    """``noise`` has the power ``power / 10^(snr_db / 10)`` and a zero mean, to SIGMAS."""
    noise = np.asarray(noise, np.float64)
    expected = power / 10 ** (snr_db / 10)
    realised = float(np.mean(noise ** 2)) / expected
    assert abs(realised - 1) <= power_tolerance(noise.size), \
        f"realised SNR {snr_db - 10 * math.log10(realised):.3f} dB for {snr_db:.3f} dB"
    assert abs(noise.mean()) <= SIGMAS * math.sqrt(expected / noise.size)


@st.composite
def records(draw, n_min: int = 1024, n_max: int = 4096) -> np.ndarray:
    """A record [any unit]: a mean, and a fluctuation of any scale made of a Hypothesis
    array (steps and spikes on a constant), a tone and a broadband part."""
    n = draw(st.integers(n_min, n_max))
    parts = draw(hnp.arrays(np.float64, n, elements=st.floats(-1.0, 1.0)))
    weights = draw(st.lists(st.floats(0.0, 1.0), min_size=3, max_size=3))
    if not any(weights):
        weights[1] = 1.0  # a fluctuation there must be
    cycles = draw(st.floats(0.5, n / 2.5))
    rng = np.random.default_rng(draw(st.integers(0, 2 ** 32)))
    t = np.arange(n) / n
    fluctuation = (weights[0] * parts + weights[1] * np.sin(2 * np.pi * cycles * t + 1.0)
                   + weights[2] * rng.standard_normal(n))
    x = draw(st.floats(-1e3, 1e3)) + draw(st.floats(1e-6, 1e3)) * fluctuation
    assume(np.ptp(x) > 0 and fluctuation_power(x) > 0)
    return x


snrs = st.floats(-10.0, 40.0)
noise_seeds = st.integers(0, 2 ** 32)


@given(records(), snrs, noise_seeds)
def test_add_noise_gives_the_snr_on_the_records_own_fluctuation(x, snr_db, seed):
    noisy = add_noise(x, snr_db, np.random.default_rng(seed))
    assert noisy.shape == x.shape and noisy.dtype == np.float64
    assert_snr(noisy - x, snr_db, fluctuation_power(x))


@given(st.lists(records(2048, 2048), min_size=2, max_size=4), snrs, noise_seeds,
       st.booleans())
def test_add_noise_sets_each_records_level_on_its_own_power_or_the_given_one(
        rows, snr_db, seed, given_power):
    """A batch (records along the first axis): each record's own fluctuation, or the
    power given per record (a noise floor's, a reference's)."""
    x = np.stack(rows)
    rng = np.random.default_rng(seed)
    powers = rng.uniform(0.1, 10.0, len(rows)) * np.array([fluctuation_power(r) for r in rows])
    noisy = add_noise(x, snr_db, np.random.default_rng(seed),
                      powers if given_power else None)
    for row, clean, noisy_row, power in zip(range(len(rows)), x, noisy, powers, strict=True):
        assert_snr(noisy_row - clean, snr_db, power if given_power else
                   fluctuation_power(rows[row]))


N_SAMPLES, FS = 4096, 5120.0


@pytest.fixture(scope="module")
def noise_file(tmp_path_factory):
    """Four records of 4096 samples with healthy references, written by the store's own
    writer: fluctuations of different sizes about different speeds, each reference's
    power a 25th to 16 times its record's (the two definitions 6 to 14 dB apart, far
    outside the tolerance)."""
    from datasets.labels import SEVERITY_FIELDS, multi_hot
    from datasets.store import PartStore, assemble

    path = tmp_path_factory.mktemp("properties_noise") / "noise.h5"
    written = {"signal": [], "reference": [], "nominal_speed": []}
    rng = np.random.default_rng(30)
    t = np.arange(N_SAMPLES) / FS
    parts = PartStore(path)
    parts.open("synthetic", "synthetic: true\n", overwrite=True)
    for i, (rpm, size, ref_size) in enumerate([(600.0, 0.01, 0.005), (800.0, 1e-4, 4e-4),
                                               (1000.0, 0.05, 0.1), (1200.0, 1e-3, 2e-4)]):
        omega = rpm * 2 * np.pi / 60 * 0.1574

        def fluctuation(amplitude, omega=omega):
            return omega * amplitude * (np.sin(2 * np.pi * rng.uniform(20, 200) * t)
                                        + 0.3 * rng.standard_normal(N_SAMPLES))

        kinds = multi_hot(0)
        labels = {"kinds": kinds, "class_id": 0, "contributions": kinds.astype(np.float32),
                  "planet": np.full(6, -1, np.int8),
                  **{name: np.full(6, np.nan, np.float32) for name in SEVERITY_FIELDS}}
        written["nominal_speed"].append(omega)
        for key, amplitude in (("signal", size), ("reference", ref_size)):
            written[key].append(fluctuation(amplitude).astype(np.float32))
        parts.write({"index": i, "signal": written["signal"][-1],
                     "reference": written["reference"][-1],
                     "nominal_speed": float(omega), "labels": labels,
                     "operating": (rpm, 50.0), "case": {"synthetic": i}, "seed": i,
                     "simulations": 1, "seconds": 0.0})
    assemble(parts, range(4), fs=FS, config_yaml="synthetic: true\n",
             fingerprint="synthetic")
    parts.remove()
    return path, written


@given(snrs, noise_seeds, st.sampled_from(["record", "reference"]), st.integers(0, 100))
def test_the_loaders_noise_has_the_snr_on_the_record_or_its_reference(
        noise_file, snr_db, seed, snr_on, epoch):
    """Each item (one per record: the whole noisy record) against what was written."""
    path, written = noise_file
    ds = IASDataset(path, snr_db=snr_db, noise_seed=seed, snr_on=snr_on)
    ds.set_epoch(epoch)
    assert len(ds) == 4
    for i in range(len(ds)):
        served = ds.signal(i)  # float64
        stored = written["signal"][i].astype(np.float64)
        noise = served - (stored + written["nominal_speed"][i])
        on = written["signal" if snr_on == "record" else "reference"][i]
        assert_snr(noise, snr_db, fluctuation_power(on))
