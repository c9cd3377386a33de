"""Labelled records of the simulated bearing test rig, for a classifier trained on simulation.

Each record is one :func:`sim.simulate_rig` run of a named rig (``configs/rig/``,
:func:`sim.load_rig`) with one condition of :data:`CLASSES`: healthy, or a localized
spall on the inner race, the outer race or a ball. A record is drawn from its own
random stream (:func:`record_rng`: the base seed, the rig, the class and the record's
index), so the same seed gives the same record bit for bit, whatever else is drawn.

Two distributions (docs/RIG_CLASSIFIER.md, "Training distribution"):

- ``realism=True`` randomises what a user cannot know in advance: the housing's
  modes (how many, where, damping, modal masses), the sensor's angle, the radial load,
  the shaft's mass, the bearing's contact stiffness, clearance and damping, the speed
  within the rig's range and the error of the speed the user reads, the cage's slip,
  the spall's width, depth, edges and position, and what the accelerometer adds to the
  bearing's own signal: shaft-harmonic and stray tones, broadband noise (white and
  coloured) at a random level and, unless ``knocks=False``, in most records the
  machine's own random impacts (:func:`machine_knocks`);
- ``realism=False`` is the nominal rig: the YAML file's case at each published
  operating point, published fault sizes (MFPT publishes none: the middle CWRU size),
  spalls at the load zone's centre, no slip, no added noise or tones, the speed known
  exactly. Records differ only by operating point, size and, through the windows, the
  time they start.

Records are cut into non-overlapping windows (:func:`cut_windows`) as the real
recordings are. The module needs no torch.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.signal

import sim

CLASSES = ("healthy", "inner", "outer", "ball")
"""The conditions, in the classifier's label order."""
KINDS = {"inner": "localized_inner", "outer": "localized_outer", "ball": "localized_ball"}
"""The :class:`sim.Fault` kind of each faulty class."""
RIGS = ("cwru_6205_de", "mfpt")
"""The named rigs the generator draws from."""
SPEED_RANGE_RPM = {"cwru_6205_de": (1720.0, 1800.0), "mfpt": (1470.0, 1530.0)}
"""Shaft speed drawn per rig [rpm]: CWRU's 0-3 hp speeds (1730-1797 rpm) and a margin;
MFPT's 25 Hz within 2 %."""
LOAD_RANGE_N = {"cwru_6205_de": (20.0, 500.0), "mfpt": (5.0 * sim.rig.LBF, 300.0 * sim.rig.LBF)}
"""Radial load drawn per rig (log-uniform) [N]: CWRU's is not published (the YAML's
50 N is a guess); MFPT publishes 0-300 lbf, and the model needs a load > 0."""
CWRU_MIDDLE_SIZE = "0.014in"
"""The nominal spall of MFPT, whose size is not published (``realism=False``)."""
SETTLE_TIME = 0.2
"""Simulated time dropped before each record [s]."""
MAX_DRAWS = 5
"""Draws of a record's case before a failure of the simulation is raised."""


@dataclass(frozen=True)
class RigRecord:
    """One simulated accelerometer record.

    Attributes
    ----------
    signal : ndarray
        (n,) housing acceleration with whatever the sensor adds [m/s^2].
    fs : float
        Sampling rate [Hz].
    shaft_hz : float
        The shaft speed the user would read [Hz] (the true one with a reading error
        where ``realism``).
    rig : str
        The named rig (:data:`RIGS`).
    label : str
        One of :data:`CLASSES`.
    case : sim.RigCase
        What was simulated.
    extras : dict
        The drawn sensor additions (noise ratio, tones) and the speed error.
    """

    signal: np.ndarray = field(repr=False)
    fs: float
    shaft_hz: float
    rig: str
    label: str
    case: sim.RigCase = field(repr=False)
    extras: dict = field(default_factory=dict)


def _check_choice(name, value, accepted):
    if value not in accepted:
        raise ValueError(f"{name} = {value!r} is invalid: accepted one of {tuple(accepted)}")


def record_rng(seed: int, rig: str, label: str, index: int) -> np.random.Generator:
    """The random stream of one record (independent of every other record's)."""
    _check_choice("rig", rig, RIGS)
    _check_choice("label", label, CLASSES)
    if not (isinstance(seed, int) and seed >= 0 and isinstance(index, int) and index >= 0):
        raise ValueError(f"seed = {seed!r}, index = {index!r}: accepted integers >= 0")
    return np.random.default_rng(np.random.SeedSequence(
        seed, spawn_key=(RIGS.index(rig), CLASSES.index(label), index)))


def _log_uniform(rng, low, high):
    return float(math.exp(rng.uniform(math.log(low), math.log(high))))


MODES = ("yaml", "healthy")
"""Where the housing modes are drawn around (docs/RIG_CLASSIFIER.md): ``yaml``, the
placements in ``configs/rig/*.yaml`` (v1-v3, read off the fault recordings' spectra);
``healthy``, v4's, those identified from the rig's healthy recording alone
(:attr:`sim.NamedRig.healthy_modes`), or, where none is held, nowhere in particular."""
NOMINAL_DAMPING, NOMINAL_MODAL_MASS = 0.05, 1.0
"""The nominal rig's modal damping and mass with ``modes="healthy"`` (the YAML's own
guesses)."""


def _modes_top(base: sim.RigCase, fs: float) -> float:
    """The highest mode drawn [Hz]: 0.45 fs, and within what the rig's step resolves."""
    return min(0.45 * fs, 0.9 / (8 * base.step))


def _check_modes(modes: str) -> None:
    if modes not in MODES:
        raise ValueError(f"modes = {modes!r} is invalid: accepted one of {MODES}")


def nominal_modes(named: sim.NamedRig, modes: str = "yaml") -> tuple:
    """The nominal rig's housing modes: the YAML's (``yaml``); with ``healthy``, those
    identified from the healthy recording at their frequencies, or where none is held
    one mode at the log centre of 800 Hz and the top (:func:`_modes_top`)."""
    _check_modes(modes)
    if modes == "yaml":
        return named.case.resonances
    base = named.case
    freqs = named.healthy_modes or (math.sqrt(800.0 * _modes_top(base, base.fs)),)
    return tuple(sim.Resonance(frequency=float(f), damping_ratio=NOMINAL_DAMPING,
                               modal_mass=NOMINAL_MODAL_MASS) for f in freqs)


def _random_modes(rng, base: sim.RigCase, fs: float, healthy=None) -> tuple:
    """1-4 housing modes: half the time the modes known (the YAML's, moved by up to
    -40/+60 %; with ``healthy``, those identified from the healthy recording, moved by
    x0.8-1.25), each kept with p 0.8, else anywhere between 800 Hz and 0.45 fs
    (log-uniform; every time where ``healthy`` is empty); damping 0.01-0.12, modal mass
    0.3-5 kg."""
    top = _modes_top(base, fs)
    known, spread = ((base.resonances and [r.frequency for r in base.resonances], (0.6, 1.6))
                     if healthy is None else (list(healthy), (0.8, 1.25)))
    if known and rng.random() < 0.5:
        freqs = [f * _log_uniform(rng, *spread) for f in known]
        keep = rng.random(len(freqs)) < 0.8
        keep[rng.integers(len(freqs))] = True
        freqs = [f for f, k in zip(freqs, keep, strict=True) if k]
    else:
        freqs = [_log_uniform(rng, 800.0, top) for _ in range(int(rng.integers(1, 5)))]
    return tuple(sim.Resonance(frequency=float(min(max(f, 300.0), top)),
                               damping_ratio=float(rng.uniform(0.01, 0.12)),
                               modal_mass=_log_uniform(rng, 0.3, 5.0)) for f in freqs)


def _random_fault(rng, label: str, bearing: sim.Bearing) -> sim.Fault:
    width = _log_uniform(rng, 0.1e-3, 1.0e-3)
    if label == "ball":
        width = min(width, 0.4 * bearing.ball_diameter)
    position = rng.uniform(-120.0, 120.0) if label == "outer" else rng.uniform(0.0, 360.0)
    return sim.Fault(kind=KINDS[label], width=width, depth=_log_uniform(rng, 0.02e-3, 0.3e-3),
                     position_deg=float(position), edge_fraction=float(rng.uniform(0.0, 0.5)))


def draw_case(rig: str, label: str, rng: np.random.Generator, *, realism: bool = True,
              duration: float = 2.0, index: int = 0, modes: str = "yaml") -> sim.RigCase:
    """The rig case of one record (module docstring: the two distributions; ``modes``:
    :data:`MODES`)."""
    _check_modes(modes)
    named = sim.load_rig(rig)
    base = replace(named.case, duration=duration, settle_time=SETTLE_TIME,
                   name=f"{rig}/{label}")
    if not realism:
        point = named.operating_points[index % len(named.operating_points)]
        case = named.at(point["label"], fs=named.case.fs, duration=duration,
                        settle_time=SETTLE_TIME, name=base.name,
                        resonances=nominal_modes(named, modes))
        if label == "healthy":
            return case
        sizes = named.fault_sizes or sim.load_rig("cwru_6205_de").fault_sizes
        size = sizes[(index // len(named.operating_points)) % len(sizes)] \
            if named.fault_sizes else next(s for s in sizes if s["label"] == CWRU_MIDDLE_SIZE)
        return case.with_faults(sim.Fault(kind=KINDS[label], width=size["width"],
                                          depth=size["depth"]))
    br = base.bearing
    bearing = replace(br, contact_stiffness=br.contact_stiffness * _log_uniform(rng, 0.5, 2.0),
                      clearance=br.clearance * float(rng.uniform(0.0, 3.0)),
                      race_damping=br.race_damping * _log_uniform(rng, 0.3, 3.0))
    case = replace(base, bearing=bearing,
                   shaft_speed_rpm=float(rng.uniform(*SPEED_RANGE_RPM[rig])),
                   radial_load=_log_uniform(rng, *LOAD_RANGE_N[rig]),
                   shaft_mass=_log_uniform(rng, 2.0, 20.0),
                   sensor_angle_deg=float(rng.uniform(-45.0, 45.0)),
                   resonances=_random_modes(rng, base, base.fs, None if modes == "yaml"
                                            else named.healthy_modes),
                   slip_rms=float(rng.uniform(0.002, 0.02)),
                   slip_bandwidth=float(rng.uniform(2.0, 20.0)),
                   seed=int(rng.integers(2 ** 62)))
    if label != "healthy":
        case = case.with_faults(_random_fault(rng, label, bearing))
    return case


NOISE_RATIO_HEALTHY = (1.0, 1000.0)
"""Noise rms over the healthy record's own rms (log-uniform): from a rig whose own
vibration (the loaded bearing's varying compliance, at BPFO) shows, to one where the
rest of the machine buries it."""
SNR_FAULT = (0.1, 10.0)
"""A faulty record's rms over the noise's (log-uniform): from a spall barely above the
rest of the machine to one that dominates the record."""


def sensor_additions(rng: np.random.Generator, x: np.ndarray, fs: float, shaft_hz: float,
                     faulty: bool) -> tuple[np.ndarray, dict]:
    """What the accelerometer adds to the bearing's signal ``x``: broadband noise, a
    random share of it through a random band-pass (the rest white), of rms
    :data:`NOISE_RATIO_HEALTHY` times x's (healthy) or x's over :data:`SNR_FAULT`
    (faulty); shaft harmonics 1-8 and 0-3 stray tones (20 Hz to fs/4), each of rms 1-100 %
    of the noise's (log-uniform, random phase). Every feature is a ratio, so only these
    relative levels matter."""
    n = x.size
    t = np.arange(n) / fs
    rms = float(np.std(x)) or 1.0
    if faulty:
        level = rms / _log_uniform(rng, *SNR_FAULT)
    else:
        level = rms * _log_uniform(rng, *NOISE_RATIO_HEALTHY)
    tones = np.zeros(n)
    for k in range(1, 9):
        tones += _log_uniform(rng, 0.01, 1.0) * level * math.sqrt(2) * np.cos(
            2 * math.pi * k * shaft_hz * t + rng.uniform(0, 2 * math.pi))
    stray = [_log_uniform(rng, 20.0, fs / 4) for _ in range(int(rng.integers(0, 4)))]
    for f in stray:
        tones += _log_uniform(rng, 0.01, 1.0) * level * math.sqrt(2) * np.cos(
            2 * math.pi * f * t + rng.uniform(0, 2 * math.pi))
    white = rng.standard_normal(n)
    centre = _log_uniform(rng, 300.0, 0.4 * fs)
    sos = scipy.signal.butter(2, [centre / 1.3, min(centre * 1.3, 0.49 * fs)], btype="bandpass",
                              fs=fs, output="sos")
    coloured = scipy.signal.sosfilt(sos, rng.standard_normal(n))
    coloured /= np.std(coloured) or 1.0
    mix = float(rng.uniform(0.0, 1.0))
    noise = math.sqrt(1 - mix) * white + math.sqrt(mix) * coloured
    out = x + tones + level * noise
    return out, {"signal_to_noise": rms / level, "noise_rms": level,
                 "coloured_share": mix, "stray_hz": stray, "band_centre_hz": centre}


IMPULSE_CHANCE = 0.7
"""Share of randomised records with machine knocks (:func:`machine_knocks`)."""


def machine_knocks(rng: np.random.Generator, n: int, fs: float, level: float
                   ) -> tuple[np.ndarray, dict]:
    """Impacts that are not the bearing's: at random times (a Poisson process of 1-100
    a second, log-uniform), of random amplitudes (1-30 times ``level``, log-uniform,
    random sign), each ringing one random mode (500 Hz to 0.45 fs, damping ratio
    0.02-0.1). A healthy machine knocks too (loose parts, the coupling, electrical
    spikes): kurtosis alone does not tell a fault."""
    rate = _log_uniform(rng, 1.0, 100.0)
    count = int(rng.poisson(rate * n / fs))
    train = np.zeros(n)
    if count:
        at = rng.integers(0, n, count)
        np.add.at(train, at, rng.choice((-1.0, 1.0), count)
                  * np.exp(rng.uniform(0.0, math.log(30.0), count)))
    f = _log_uniform(rng, 500.0, 0.45 * fs)
    zeta = float(rng.uniform(0.02, 0.1))
    t = np.arange(int(min(n, math.ceil(5 * fs / (2 * math.pi * f * zeta))))) / fs
    kernel = np.exp(-2 * math.pi * f * zeta * t) * np.sin(2 * math.pi * f * t)
    out = level * scipy.signal.fftconvolve(train, kernel / np.abs(kernel).max())[:n]
    return out, {"knock_rate": rate, "knocks": count, "knock_hz": f}


def generate_record(rig: str, label: str, seed: int, index: int, *, realism: bool = True,
                    duration: float = 2.0, knocks: bool = True,
                    modes: str = "yaml") -> RigRecord:
    """One record: its case drawn (:func:`draw_case`), simulated, the sensor's additions
    (with :func:`machine_knocks` in :data:`IMPULSE_CHANCE` of them, unless ``knocks`` is
    False) and the user's speed reading drawn where ``realism``."""
    rng = record_rng(seed, rig, label, index)
    for attempt in range(MAX_DRAWS):
        case = draw_case(rig, label, rng, realism=realism, duration=duration, index=index,
                         modes=modes)
        try:
            x = sim.simulate_rig(case).housing_accel
            break
        except (RuntimeError, sim.SimulationError):
            # sim.bearing_load_distribution's root finder fails for a few draws (light
            # load, small clearance, stiff contact); the record's own stream draws again.
            if attempt == MAX_DRAWS - 1 or not realism:
                raise
    extras = {"draws": attempt + 1}
    shaft_hz = case.shaft_hz
    if realism:
        x, added = sensor_additions(rng, x, case.fs, case.shaft_hz, bool(case.faults))
        extras.update(added)
        if knocks and rng.random() < IMPULSE_CHANCE:
            k, added = machine_knocks(rng, x.size, case.fs, added["noise_rms"])
            x = x + k
            extras.update(added)
        error = float(rng.uniform(-0.005, 0.005))
        shaft_hz *= 1 + error
        extras["speed_error"] = error
    return RigRecord(signal=np.asarray(x, dtype=float), fs=float(case.fs), shaft_hz=shaft_hz,
                     rig=rig, label=label, case=case, extras=extras)


def generate(n_per_class: int, seed: int, *, rigs=RIGS, realism: bool = True,
             duration: float = 2.0, first_index: int = 0, knocks: bool = True,
             progress=None, modes: str = "yaml") -> list[RigRecord]:
    """``n_per_class`` records of every class on every rig, indices ``first_index``
    onwards (disjoint index ranges give disjoint records under one seed)."""
    if not (isinstance(n_per_class, int) and n_per_class >= 1):
        raise ValueError(f"n_per_class = {n_per_class!r} is invalid: accepted an integer >= 1")
    out = []
    for rig in rigs:
        for label in CLASSES:
            for i in range(first_index, first_index + n_per_class):
                out.append(generate_record(rig, label, seed, i, realism=realism,
                                           duration=duration, knocks=knocks, modes=modes))
                if progress is not None:
                    progress(len(out))
    return out


def cut_windows(x: np.ndarray, fs: float, window: float) -> np.ndarray:
    """Non-overlapping windows of ``window`` seconds from the start, (n_windows, n);
    the remainder dropped."""
    n = int(round(window * fs))
    x = np.asarray(x, dtype=float)
    if n < 1 or x.ndim != 1:
        raise ValueError(f"window = {window!r} s of a signal of shape {x.shape}: accepted a "
                         "1-D signal and a window of at least one sample")
    count = x.size // n
    return x[:count * n].reshape(count, n)
