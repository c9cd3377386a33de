"""The schema-2 effects as arrays the kernel reads: random realisations and excitations.

:class:`sim.parameters.Effects` and the unit's geometric errors of
:class:`sim.parameters.Gearbox` describe what a real gearbox adds to the ideal model;
this module draws their realisations and turns them into plain arrays for
:func:`sim.rhs.accelerations`:

- **drive table**: every time-varying input, sampled at the output rate ``fs`` over
  the whole simulated span and read by linear interpolation: each planet bearing's
  cage-angle fluctuation (slip) [rad] with its cosine and sine, the load torque's
  fluctuation [N m], the motor's speed reference (angle [rad] and rate [rad/s]) that
  its PI loop tracks, cos and sin of the carrier's angle for the weights, and each
  mesh's eccentricity excitation [m] with its rate. The random bands are at most
  fs / 8 (checked by :class:`sim.Case`) and the rotation rates far below fs, so the
  interpolation's error, about ``(2 pi f / fs)^2 / 8`` of a component at f, is at
  most 1e-3 at the band edge and 1e-5 for the rotations (their phase steps 0.001-0.03
  rad a sample); a table spares the kernel every sine and cosine.
- **ball offsets**: each ball's angle from even spacing, drawn once per record.
- **per-ball waviness**: each ball's waviness phase and amplitude.
- **gravity**: the weights as two generalised-force vectors multiplying cos and sin of
  the carrier's nominal angle (the ground's vertical turns backwards in the carrier
  frame).
- **mesh excitation**: the eccentricities' displacement excitation of each mesh, a sum
  of sinusoids at the sun's, the planets' and the ring's rotation rates relative to the
  carrier (tabulated with the drive).

Every random effect draws from a stream of its own, ``SeedSequence(seed,
spawn_key=(effect, planet))``, so switching one on or off leaves the others' draws
alone; with an effect off nothing is drawn for it and the kernel takes its ideal path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.integrate
import scipy.signal

GRAVITY = 9.80665
"""Standard gravity [m/s^2]."""
STEEL_DENSITY = 7850.0
"""[kg/m^3], for the balls' weight."""
STREAMS = {"slip": 0, "ball_spacing": 1, "ball_phase": 2, "ball_amplitude": 3, "load": 4,
           "speed": 5, "start": 6}
"""Spawn key of each random effect's stream."""
START_KEYS = {"carrier": 0, "mesh": 1, "cage": 2, "fault": 3, "gear": 4}
"""Second spawn key of each start angle's stream (:func:`start_angles`)."""


def stream(seed: int, effect: str, *more: int) -> np.random.Generator:
    """The random stream of one effect (and, where given, one planet) of a record."""
    return np.random.default_rng(np.random.SeedSequence(seed,
                                                        spawn_key=(STREAMS[effect], *more)))


def band_limited_noise(rng: np.random.Generator, n: int, fs: float, bandwidth: float
                       ) -> np.ndarray:
    """Zero-mean Gaussian noise of unit rms, low-passed to ``bandwidth`` [Hz].

    White noise through a second-order Butterworth low-pass, forwards and backwards
    (zero phase), with a lead-in of ten time constants on each side so that the
    filter's start-up does not show; then its sample mean removed and its sample rms
    set to 1, so that the rms a user asks for is the realisation's.
    """
    lead = int(math.ceil(10 * fs / (2 * math.pi * bandwidth))) + 1
    white = rng.standard_normal(n + 2 * lead)
    sos = scipy.signal.butter(2, bandwidth, fs=fs, output="sos")
    x = scipy.signal.sosfiltfilt(sos, white)[lead:lead + n]
    x = x - x.mean()
    rms = math.sqrt(float(np.mean(x * x)))
    return x / rms if rms > 0 else x


def integral(x: np.ndarray, fs: float) -> np.ndarray:
    """The running integral of samples at ``fs`` from t = 0 (0 at the first sample)."""
    return scipy.integrate.cumulative_trapezoid(x, dx=1.0 / fs, initial=0.0)


@dataclass(frozen=True)
class DriveTable:
    """Every time-varying input of the effects, tabulated at the output rate.

    The kernel reads each row by linear interpolation between samples (the index and
    fraction found once per call). Rows, by what reads them:

    Attributes
    ----------
    values : ndarray
        ``(n_rows, n)`` samples at ``rate``, from t = 0.
    rate : float
        Their sampling rate [Hz].
    forces : ndarray
        ``(n_force_rows, 3)``: row, coordinate and gain of each row that pushes one
        coordinate (the load torque's fluctuation on the load; the speed reference's
        angle and rate through the PI gains on the motor).
    slip : ndarray
        Per planet bearing, the first of its three rows (the cage-angle fluctuation xi
        [rad], cos xi, sin xi), or -1.
    gravity : int
        The first of the two rows cos(Omega t), sin(Omega t) that the weights' force
        vectors multiply, or -1.
    mesh : ndarray
        Per mesh, the first of its two rows (the eccentricities' excitation [m] and its
        rate [m/s]), or -1.
    """

    values: np.ndarray
    rate: float
    forces: np.ndarray
    slip: np.ndarray
    gravity: int
    mesh: np.ndarray

    @property
    def empty(self) -> bool:
        return self.values.shape[0] == 0


def drive_table(case, *, motor: int, load: int, speed_gains, cage_speed: float,
                carrier_speed: float, gravity_on: bool, mesh_rates: np.ndarray,
                mesh_coefficients: np.ndarray, carrier_start: float = 0.0) -> DriveTable:
    """The drive table of a case: the rows its effects ask for, none when all are off.

    Parameters
    ----------
    case : sim.Case
        Its ``effects``, operating point and signal (the span and rate).
    motor, load : int
        The motor's and the load's rotation coordinates.
    speed_gains : tuple of float
        ``(K_i, K_p)`` of the motor's PI speed loop [N m/rad, N m s/rad].
    cage_speed, carrier_speed : float
        The cage's kinematic speed relative to the carrier, and the carrier's [rad/s].
    gravity_on : bool
        Whether the weights act (their rows cos and sin of the carrier's angle).
    mesh_rates, mesh_coefficients : ndarray
        The eccentricities' excitation (:func:`mesh_excitation`).
    carrier_start : float
        The carrier's angle at t = 0 [rad] (:func:`start_angles`).
    """
    fx, sig = case.effects, case.signal
    n_planets = case.gearbox.n_planets
    fs = sig.fs
    # The whole simulated span, the settle time and the filter's padding included.
    from .stepping import PAD_SAMPLES

    n = int(round(sig.settle_time * fs)) + int(round(sig.duration * fs)) + PAD_SAMPLES + 2
    t = np.arange(n) / fs
    rows, forces = [], []
    slip = np.full(n_planets, -1, dtype=np.int64)
    if fx.slip_rms > 0:
        for p in range(n_planets):
            s = fx.slip_rms * band_limited_noise(stream(fx.seed, "slip", p), n, fs,
                                                 fx.slip_bandwidth)
            xi = integral(cage_speed * s, fs)  # the cage's speed times its slip
            slip[p] = len(rows)
            rows += [xi, np.cos(xi), np.sin(xi)]
    if fx.load_fluctuation_rms > 0 or fx.load_periodic_amplitude > 0:
        fluctuation = np.zeros(n)
        if fx.load_fluctuation_rms > 0:
            fluctuation += fx.load_fluctuation_rms * band_limited_noise(
                stream(fx.seed, "load"), n, fs, fx.load_fluctuation_bandwidth)
        if fx.load_periodic_amplitude > 0:
            fluctuation += fx.load_periodic_amplitude * np.sin(
                2 * math.pi * fx.load_periodic_frequency * t)
        forces.append((len(rows), load, -1.0))  # the load torque brakes the output
        rows.append(case.operating.load_torque * fluctuation)
    if fx.speed_noise_rms > 0:
        k_i, k_p = speed_gains
        rate = case.operating.input_speed * fx.speed_noise_rms * band_limited_noise(
            stream(fx.seed, "speed"), n, fs, fx.speed_noise_bandwidth)
        for values, gain in ((integral(rate, fs), k_i), (rate, k_p)):
            forces.append((len(rows), motor, gain))  # the PI loop pulls towards it
            rows.append(values)
    gravity = -1
    if gravity_on:
        gravity = len(rows)
        angle = carrier_speed * t + carrier_start if carrier_start else carrier_speed * t
        rows += [np.cos(angle), np.sin(angle)]
    mesh = np.full(mesh_coefficients.shape[0], -1, dtype=np.int64)
    if mesh_rates.size:
        phase = np.outer(mesh_rates, t)
        cos, sin = np.cos(phase), np.sin(phase)
        for m in range(mesh_coefficients.shape[0]):
            a, b = mesh_coefficients[m, :, 0], mesh_coefficients[m, :, 1]
            mesh[m] = len(rows)
            rows += [a @ cos + b @ sin, (mesh_rates * b) @ cos - (mesh_rates * a) @ sin]
    values = np.array(rows, dtype=float).reshape(len(rows), n)
    return DriveTable(values=values, rate=fs,
                      forces=np.array(forces, dtype=float).reshape(len(forces), 3),
                      slip=slip, gravity=gravity, mesh=mesh)


@dataclass(frozen=True)
class StartAngles:
    """Where a record's turning parts stand at t = 0 (:attr:`sim.Effects.start_phases`).

    Attributes
    ----------
    carrier : float
        The carrier's angle against the ground [rad] (gravity's direction, the held
        ring's eccentricity).
    mesh : float
        The mesh cycle's phase [cycles], added to every mesh's (the meshes keep their
        phases relative to each other, which the geometry sets).
    cages : ndarray
        ``(n_planets,)`` each cage's angle [rad] from ball 0 at the load-zone centre.
    sun, planets : float, ndarray
        The sun's and each planet's turn [rad] relative to the carrier, which carries
        its eccentricity round.
    """

    carrier: float
    mesh: float
    cages: np.ndarray
    sun: float
    planets: np.ndarray


def start_angles(case) -> StartAngles:
    """The record's start angles, uniform, each from its own stream; zeros when off."""
    fx, n_p = case.effects, case.gearbox.n_planets
    if not fx.start_phases:
        return StartAngles(0.0, 0.0, np.zeros(n_p), 0.0, np.zeros(n_p))

    def angle(*key):
        return float(stream(fx.seed, "start", *key).uniform(0.0, 2 * math.pi))

    k = START_KEYS
    return StartAngles(carrier=angle(k["carrier"]),
                       mesh=float(stream(fx.seed, "start", k["mesh"]).uniform(0.0, 1.0)),
                       cages=np.array([angle(k["cage"], p) for p in range(n_p)]),
                       sun=angle(k["gear"], 0),
                       planets=np.array([angle(k["gear"], 1, p) for p in range(n_p)]))


FREE_PLACES = (0, 1, 2, 4, 5)
"""Fault kinds (:data:`sim.FAULT_KINDS` codes) whose place on its part is free: the race
and ball waviness (their phase), an outer-race and a ball spall. An inner-race spall's
place is measured from the load zone, which the carrier fixes."""


def with_start_places(case, faults: np.ndarray) -> np.ndarray:
    """The packed faults with each free place (:data:`FREE_PLACES`) turned by a uniform
    angle of the fault's own (keyed on its identity, :func:`fault_keys`), in column 4:
    a spall's centre, a waviness's phase [rad]. Unchanged when start phases are off."""
    fx = case.effects
    if not fx.start_phases or faults.shape[0] == 0:
        return faults
    out = faults.copy()
    for f, key in enumerate(fault_keys(faults, "identity")):
        if int(faults[f, 0]) in FREE_PLACES:
            out[f, 4] += stream(fx.seed, "start", START_KEYS["fault"], *key).uniform(
                0.0, 2 * math.pi)
    return out


def ball_offsets(case) -> np.ndarray:
    """Each ball's angle from even spacing [rad], ``(n_planets, n_balls)`` (zeros when off)."""
    fx = case.effects
    n_planets, n_balls = case.gearbox.n_planets, case.bearing.n_balls
    out = np.zeros((n_planets, n_balls))
    if fx.ball_spacing_rms_deg > 0:
        for p in range(n_planets):
            out[p] = math.radians(fx.ball_spacing_rms_deg) * stream(
                fx.seed, "ball_spacing", p).standard_normal(n_balls)
    return out


def ball_steps(offsets: np.ndarray) -> np.ndarray:
    """The angle from each ball to the next, ``(n_planets, n_balls)`` [rad].

    Ball j sits at ``cage + j step + d_j``; from it to ball j + 1 (ball 0 after the
    last) is ``step + d_{j+1} - d_j``. The kernel walks round the balls by these
    rotations as it walks by ``step`` round evenly spaced ones, at the same cost.
    """
    n_balls = offsets.shape[1]
    return 2 * math.pi / n_balls + np.roll(offsets, -1, axis=1) - offsets


def fault_ball_terms(case, faults: np.ndarray, offsets: np.ndarray) -> tuple:
    """Per fault, what the kernel turns each ball's term by on balls of their own.

    Returns
    -------
    start : ndarray
        ``(n_faults, 2)``: a race waviness of order N, (cos, sin) of ``N d_0``, the
        first ball's shift in the waviness's argument; (1, 0) for every other fault.
    per_ball : ndarray
        ``(n_faults, n_balls, 2)``. A race waviness: (cos, sin) of N times the angle from
        ball j to ball j + 1 (:func:`ball_steps`), by which the kernel walks its term
        from ball to ball. A ball waviness: ``(A_j cos t_j, A_j sin t_j) / A`` with ball
        j's own phase t_j and amplitude A_j (the fault's amplitude A times a spread), so
        that ball j's term is ``A_j cos(N psi + t_j)``. Every other fault: (1, 0).
    """
    fx = case.effects
    n_balls = case.bearing.n_balls
    start = np.zeros((faults.shape[0], 2))
    start[:, 0] = 1.0
    out = np.zeros((faults.shape[0], n_balls, 2))
    out[:, :, 0] = 1.0
    steps = ball_steps(offsets)
    keys = fault_keys(faults, fx.fault_streams)
    for f in range(faults.shape[0]):
        kind, planet, order = int(faults[f, 0]), int(faults[f, 1]), faults[f, 2]
        if kind <= 1:
            start[f] = math.cos(order * offsets[planet, 0]), math.sin(order * offsets[planet, 0])
            out[f, :, 0] = np.cos(order * steps[planet])
            out[f, :, 1] = np.sin(order * steps[planet])
        elif kind == 2:
            phase = np.zeros(n_balls)
            scale = np.ones(n_balls)
            if fx.ball_waviness_phases:
                phase = stream(fx.seed, "ball_phase", *keys[f]).uniform(0, 2 * math.pi,
                                                                        n_balls)
            if fx.ball_waviness_spread > 0:
                scale = np.clip(1.0 + fx.ball_waviness_spread * stream(
                    fx.seed, "ball_amplitude", *keys[f]).standard_normal(n_balls), 0, None)
            out[f, :, 0] = scale * np.cos(phase)
            out[f, :, 1] = scale * np.sin(phase)
    return start, out


def fault_keys(faults: np.ndarray, keyed_on: str) -> list[tuple[int, ...]]:
    """Each packed fault's key in its streams (:attr:`sim.Effects.fault_streams`).

    ``identity``: (planet, kind, how many faults of that kind on that planet come
    before it), the same for a fault alone as in any compound that holds it;
    ``list_position``: (planet, its row), schema 2.0's key.
    """
    keys, seen = [], {}
    for f in range(faults.shape[0]):
        kind, planet = int(faults[f, 0]), int(faults[f, 1])
        if keyed_on == "identity":
            index = seen.get((kind, planet), 0)
            seen[(kind, planet)] = index + 1
            keys.append((planet, kind, index))
        else:
            keys.append((planet, f))
    return keys


def needs_ball_terms(case) -> bool:
    """Whether any ball's terms differ from the ideal model's (the kernel's slow path)."""
    fx = case.effects
    return bool(fx.ball_spacing_rms_deg > 0 or fx.ball_waviness_phases
                or fx.ball_waviness_spread > 0)


def ball_mass(bearing) -> float:
    """Mass of one steel ball [kg]."""
    return STEEL_DENSITY * math.pi / 6.0 * bearing.ball_diameter ** 3


def gravity_forces(case, masses: np.ndarray, translations, planet_axes) -> np.ndarray:
    """The weights as ``(2, n_dof)``: generalised force = ``G[0] cos(Om t) + G[1] sin(Om t)``.

    In the ground frame the weight of a mass m is ``(0, -m g)``; in the frame turning
    with the carrier by ``theta = Omega t`` it is ``(-m g sin theta, -m g cos theta)``
    on (x, y), and on a planet body's (zeta, eta) axes at angle psi it is
    ``(-m g sin(theta + psi), -m g cos(theta + psi))``.

    Parameters
    ----------
    translations : list of (int, int)
        (x, y) coordinates of the sun, carrier and ring.
    planet_axes : list of (float, list of (int, int, float))
        Per planet: its angle psi [rad] and the (zeta, eta, mass) of each body on its
        axes (the planet, its races; the sprung mass's weight along eta on its own
        coordinate and along zeta through the outer race).
    """
    out = np.zeros((2, masses.size))
    fx = case.effects
    if not fx.gravity or fx.axis == "vertical":
        return out
    g = GRAVITY
    for ix, iy in translations:
        out[1, ix] = -masses[ix] * g  # -m g sin(theta)
        out[0, iy] = -masses[iy] * g  # -m g cos(theta)
    for psi, bodies in planet_axes:
        c, s = math.cos(psi), math.sin(psi)
        for iz, ie, m in bodies:
            if iz >= 0:  # -m g sin(theta + psi) = -m g (sin theta cos psi + cos theta sin psi)
                out[0, iz] += -m * g * s
                out[1, iz] += -m * g * c
            if ie >= 0:  # -m g cos(theta + psi) = -m g (cos theta cos psi - sin theta sin psi)
                out[0, ie] += -m * g * c
                out[1, ie] += m * g * s
    return out


def mesh_excitation(case, mesh_rows: np.ndarray, members: dict, rates: dict,
                    start: StartAngles | None = None) -> tuple:
    """The eccentricities' displacement excitation of each mesh.

    An eccentric gear's pitch circle is offset by e from its axis, in a direction that
    turns with it: to a mesh it is as if the gear's centre were displaced by
    ``e (cos phi, sin phi)``, ``phi = w t + phi_0`` with w its rotation rate relative
    to the carrier, projected on the mesh's deflection row. So each mesh's excitation
    is ``sum_i a_mi cos(w_i t) + b_mi sin(w_i t)`` over the sun, each planet and the
    ring; it adds to the mesh's deflection, and its rate to the deflection's rate.

    Parameters
    ----------
    mesh_rows : ndarray
        ``(n_meshes, n_dof)`` deflection rows.
    members : dict
        ``"sun"``, ``"ring"``: their (x, y) indices; ``"planets"``: each planet's
        (zeta, eta) indices.
    rates : dict
        ``"sun"``, ``"planet"``, ``"ring"``: rotation rates relative to the carrier
        [rad/s].
    start : StartAngles, optional
        Where the gears stand at t = 0: each eccentricity's phase is turned by its gear's
        angle relative to the carrier (the held ring's by minus the carrier's).

    Returns
    -------
    rates : ndarray
        ``(n_sources,)`` [rad/s].
    coefficients : ndarray
        ``(n_meshes, n_sources, 2)``: a and b [m] of each mesh and source.
    """
    gb = case.gearbox
    turned = start is not None and case.effects.start_phases
    sources = []  # (rate, x index, y index, e, phase)
    if gb.eccentricity_sun > 0:
        phase = math.radians(gb.eccentricity_sun_phase_deg)
        sources.append((rates["sun"], *members["sun"], gb.eccentricity_sun,
                        phase + start.sun if turned else phase))
    for p, e in enumerate(gb.eccentricity_planets):
        if e > 0:
            phases = gb.eccentricity_planet_phases_deg
            phase = math.radians(phases[p] if phases else 0.0)
            sources.append((rates["planet"], *members["planets"][p], e,
                            phase + start.planets[p] if turned else phase))
    if gb.eccentricity_ring > 0:
        phase = math.radians(gb.eccentricity_ring_phase_deg)
        sources.append((rates["ring"], *members["ring"], gb.eccentricity_ring,
                        phase - start.carrier if turned else phase))
    coefficients = np.zeros((mesh_rows.shape[0], len(sources), 2))
    for k, (_, ix, iy, e, phi0) in enumerate(sources):
        gx, gy = mesh_rows[:, ix], mesh_rows[:, iy]
        # gx cos(wt + phi0) + gy sin(wt + phi0) = cos wt (gx cos phi0 + gy sin phi0)
        #                                       + sin wt (gy cos phi0 - gx sin phi0)
        coefficients[:, k, 0] = e * (gx * math.cos(phi0) + gy * math.sin(phi0))
        coefficients[:, k, 1] = e * (gy * math.cos(phi0) - gx * math.sin(phi0))
    return np.array([s[0] for s in sources], dtype=float), coefficients
