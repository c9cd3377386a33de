"""What a measured IAS record is turned into before a network reads it, without torch.

The pieces :class:`datasets.preprocess.Preprocessor` puts together, and the
noise a sensor adds before any of them:

- :func:`add_noise`: white Gaussian noise at an SNR (what a measurement adds;
  training, evaluation and the benchmark add it before preprocessing);
- :func:`angle_domain`: the record resampled at equal increments of the
  carrier angle its *own* IAS integrates to (the measured record is its own
  angle reference: a deployed diagnoser has no clean twin of it);
- :func:`crop_start` and :func:`window_starts`: where an input is taken;
- :func:`normalize`: an input on its own samples (the ``normalize`` option);
- :func:`record_scalars`: numbers of the whole measured record that
  normalization takes away (``scalars``);
- :func:`record_log_spectrum` (:func:`record_power`,
  :func:`relative_log_spectrum`): the whole record's log spectrum
  (``record_spectrum``);
- ``check_*``: the options, checked, with errors naming the field.

Nothing here imports torch, so that a process that prepares records (a
benchmark, a probe, a deployed reader) need not load it; a test holds it so.
"""

from __future__ import annotations

import math

import numpy as np

NORMALIZE = ("none", "standardize", "nominal")
"""Accepted values of the ``normalize`` option (:func:`normalize`)."""
SCALARS = ("mean_speed", "log_rms", "load_torque", "log_rms_re_reference")
"""Numbers a record can carry beside its signal (:func:`record_scalars`)."""
CROP = ("center", "random", None)
"""Where a ``length`` crop is taken (:func:`crop_start`)."""


# -- options ------------------------------------------------------------------------------

def positive_int(name: str, value, what: str) -> int:
    """``value`` as an int >= 1, or a ValueError naming ``name`` and ``what`` it counts."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) \
            or value < 1:
        raise ValueError(f"{name} = {value!r}: accepted an integer >= 1 ({what})")
    return int(value)


def check_snr(snr_db):
    """The ``snr_db`` option: None, a finite float [dB], or a (low, high) pair with low <= high."""
    def number(v):
        return (isinstance(v, (int, float, np.number)) and not isinstance(v, bool)
                and math.isfinite(v))

    if snr_db is None:
        return None
    if number(snr_db):
        return float(snr_db)
    if not isinstance(snr_db, (str, bytes)):
        try:
            pair = tuple(snr_db)
        except TypeError:
            pair = ()
        if len(pair) == 2 and all(number(v) for v in pair) and pair[0] <= pair[1]:
            return float(pair[0]), float(pair[1])
    raise ValueError(f"snr_db = {snr_db!r}: accepted a finite number [dB], a pair "
                     "[low, high] of them with low <= high, or None (clean)")


def check_normalize(mode) -> str:
    """The ``normalize`` option, one of :data:`NORMALIZE`."""
    if mode not in NORMALIZE:
        raise ValueError(f"normalize = {mode!r}: accepted one of {NORMALIZE}")
    return mode


def check_scalars(scalars) -> tuple[str, ...]:
    """The ``scalars`` option as a tuple of names of :data:`SCALARS`, each once."""
    if scalars is None:
        return ()
    if isinstance(scalars, str):
        scalars = [scalars]
    names = tuple(str(v) for v in scalars)
    bad = [v for v in names if v not in SCALARS]
    if bad or len(set(names)) != len(names):
        raise ValueError(f"scalars = {list(names)}: accepted distinct names of {list(SCALARS)}")
    return names


def check_record_spectrum(spec) -> dict | None:
    """The ``record_spectrum`` option: None, or a dict of ``nfft``, ``bins``, ``floor_db``."""
    if spec is None:
        return None
    if not isinstance(spec, dict) or set(spec) - {"nfft", "bins", "floor_db"} \
            or not {"nfft", "bins"} <= set(spec):
        raise ValueError(f"record_spectrum = {spec!r}: accepted None or a dict of nfft, bins "
                         "and optionally floor_db")
    nfft, bins = spec["nfft"], spec["bins"]
    floor_db = spec.get("floor_db", -60.0)
    if isinstance(nfft, bool) or not isinstance(nfft, (int, np.integer)) or nfft < 2:
        raise ValueError(f"record_spectrum.nfft = {nfft!r}: accepted an integer >= 2 "
                         "(samples, at least the longest record)")
    if isinstance(bins, bool) or not isinstance(bins, (int, np.integer)) \
            or not 1 <= bins <= nfft // 2:
        raise ValueError(f"record_spectrum.bins = {bins!r}: accepted 1 <= bins <= nfft // 2 "
                         f"= {int(nfft) // 2}")
    if not (isinstance(floor_db, (int, float)) and -200.0 <= floor_db < 0.0):
        raise ValueError(f"record_spectrum.floor_db = {floor_db!r}: accepted -200 <= dB < 0")
    return {"nfft": int(nfft), "bins": int(bins), "floor_db": float(floor_db)}


# -- the measurement ----------------------------------------------------------------------

def add_noise(clean, snr_db: float, rng: np.random.Generator, power=None) -> np.ndarray:
    """The signal plus white Gaussian noise at an SNR.

    ``SNR = P / sigma^2`` in dB, per record (last axis). ``P`` is ``power``
    [signal units^2], broadcast against the records (e.g. the healthy
    gearbox's fluctuation power at each record's condition,
    :class:`datasets.noise_floor.NoiseFloor`), or, when None, each record's
    own fluctuation power ``mean((x - mean(x))^2)``.
    """
    clean = np.asarray(clean, dtype=np.float64)
    if power is None:
        fluct = clean - clean.mean(axis=-1, keepdims=True)
        power = np.mean(fluct * fluct, axis=-1, keepdims=True)
    else:
        power = np.asarray(power, dtype=np.float64)[..., None]
    sigma = np.sqrt(power / 10 ** (snr_db / 10))
    return clean + sigma * rng.standard_normal(clean.shape)


def vibration_power(x, fs: float, cut_hz: float) -> np.ndarray:
    """Each record's fluctuation power above ``cut_hz`` [signal units^2] (last axis).

    The periodogram's power density (:func:`scipy.signal.periodogram`: a Hann window, a
    linear trend removed, ``scaling="density"``) summed over the frequencies above the
    cut, times its resolution: a line's power or a noise's share of it, the window's
    leakage of a component a decade below the cut some 100 dB down (a healthy record's
    slow wander stands some 40 dB over the gearbox's vibration). Set on a healthy
    reference above a few times the speed loop's bandwidth, it is the gearbox's own
    vibration, not the speed control's wander (docs/benchmark/DEFINITION_2_1.md).
    """
    import scipy.signal

    if not (np.isfinite(cut_hz) and 0 < cut_hz < fs / 2):
        raise ValueError(f"cut_hz = {cut_hz!r}: accepted 0 < Hz < fs / 2 = {fs / 2:g}")
    f, p = scipy.signal.periodogram(np.asarray(x, np.float64), fs, window="hann",
                                    detrend="linear", scaling="density", axis=-1)
    return p[..., f > cut_hz].sum(axis=-1) * (f[1] - f[0])


# -- the angle domain ---------------------------------------------------------------------

def _angle(x, fs: float) -> np.ndarray:
    import scipy.integrate

    return scipy.integrate.cumulative_trapezoid(np.asarray(x, np.float64), dx=1.0 / fs,
                                                initial=0.0)


def _positive_speed(ias) -> np.ndarray:
    ias = np.asarray(ias, np.float64)
    if np.any(ias <= 0):  # the angle must grow for the resampling to be defined
        raise ValueError("a record's IAS is <= 0 rad/s somewhere: accepted records with a "
                         "positive speed for order_domain=True")
    return ias


def angle_samples(ias, fs: float, samples_per_rev: int) -> int:
    """Samples :func:`angle_domain` gives for this IAS record [rad/s] at ``fs`` [Hz].

    The whole angle steps of ``2 pi / samples_per_rev`` the record's own
    integral spans, without resampling it.

    Raises
    ------
    ValueError
        If the IAS is <= 0 rad/s anywhere (the angle must grow).
    """
    ias = _positive_speed(ias)
    return int(np.arange(0.0, _angle(ias, fs)[-1], 2 * np.pi / samples_per_rev).size)


def angle_domain(ias, fs: float, samples_per_rev: int) -> np.ndarray:
    """An IAS record [rad/s] resampled to ``samples_per_rev`` samples per carrier revolution.

    :func:`sim.analysis.angular_resample` with the record itself as the
    speed: the carrier IAS is the carrier's speed, so its integral is the
    carrier angle. The record is the *measured* one, noise included, because
    that is all a deployed diagnoser has (no clean twin exists on a real
    machine); training and evaluation read it the same way, so that a network
    is scored on what it would meet. The record is low-passed below the angle
    sampling's Nyquist frequency first (anti-aliasing), so that noise above it
    does not fold into the orders kept. It spans :func:`angle_samples` samples.
    """
    from sim.analysis import angular_resample

    ias = _positive_speed(ias)
    return angular_resample(ias, ias, fs, samples_per_rev)[1]


def to_length(x, n: int) -> np.ndarray:
    """``x`` cut to ``n`` samples, or its last sample repeated up to ``n``.

    For a record whose length in the angle domain was fixed beforehand
    (:class:`datasets.torch_dataset.IASDataset` fixes it from the stored
    record, so that its items keep one shape in every epoch): the measured
    record's noise integrates to a small angle error, so its own angle may span
    a sample more or fewer.
    """
    x = np.asarray(x)
    if x.size >= n:
        return x[:n]
    return np.concatenate([x, np.repeat(x[-1:], n - x.size)])


# -- crops and windows --------------------------------------------------------------------

def crop_start(n: int, length: int | None, crop: str | None = "center",
               rng: np.random.Generator | None = None) -> int:
    """Where a crop of ``length`` samples starts in a record of ``n`` (0 without a length).

    ``crop``: ``"center"`` (``(n - length) // 2``), ``"random"`` (uniform over
    the ``n - length + 1`` offsets, drawn from ``rng``), or None (the start).

    Raises
    ------
    ValueError
        If ``length > n``, or for ``"random"`` without an ``rng``.
    """
    if crop not in CROP:
        raise ValueError(f"crop = {crop!r}: accepted one of {CROP}")
    if length is None:
        return 0
    spare = n - length
    if spare < 0:
        raise ValueError(f"length = {length}: accepted 1 <= length <= {n} (samples of the "
                         "record)")
    if crop == "center":
        return spare // 2
    if crop == "random":
        if rng is None:
            raise ValueError("crop = 'random' needs an rng: accepted a numpy Generator")
        return int(rng.integers(spare + 1))
    return 0


def window_starts(n: int, window: int | None, hop: int | None = None) -> np.ndarray:
    """Start of each window of ``window`` samples every ``hop`` in a segment of n samples.

    ``(n - window) // hop + 1`` windows (``hop``: ``window`` when None);
    ``[0]`` without windows.
    """
    if window is None:
        return np.zeros(1, np.int64)
    hop = hop or window
    return np.arange(max((n - window) // hop + 1, 0), dtype=np.int64) * hop


def normalize(x, mode: str) -> np.ndarray:
    """Normalize signals on their own samples (last axis), the ``normalize`` option.

    ``"none"``: unchanged. ``"standardize"``: minus the mean, over the
    standard deviation (1 where it is 0). ``"nominal"``: over the mean, minus
    1. Computed in float64.
    """
    check_normalize(mode)
    x = np.asarray(x, dtype=np.float64)
    if mode == "standardize":
        std = x.std(axis=-1, keepdims=True)
        return (x - x.mean(axis=-1, keepdims=True)) / np.where(std > 0, std, 1.0)
    if mode == "nominal":
        return x / x.mean(axis=-1, keepdims=True) - 1.0
    return x.copy()


def normalize_pair(x, reference, mode: str) -> np.ndarray:
    """An input and its reference's window, ``(2, L)``, normalized so that the reference
    keeps its level against the input: ``"standardize"`` takes each one's own mean away
    and divides both by the input's standard deviation; ``"nominal"`` is each over its own
    mean, minus 1 (already a share of the speed); ``"none"``: unchanged. Float64."""
    check_normalize(mode)
    x = np.asarray(x, dtype=np.float64)
    r = np.asarray(reference, dtype=np.float64)
    if mode == "standardize":
        std = x.std()
        scale = std if std > 0 else 1.0
        return np.stack([(x - x.mean()) / scale, (r - r.mean()) / scale])
    return np.stack([normalize(x, mode), normalize(r, mode)])


# -- what a record carries beside its signal ----------------------------------------------

def record_power(x, nfft: int, bins: int) -> tuple[np.ndarray, float]:
    """The periodogram of one whole record: bins 1 to ``bins`` and the power of all but DC.

    :func:`scipy.signal.periodogram` (the mean removed, a Hann window over the
    record's own length, zero-padded to ``nfft``), in (units of x)^2; bin k
    at k / nfft of the sampling rate.

    Raises
    ------
    ValueError
        If the record is longer than ``nfft`` samples.
    """
    import scipy.signal

    x = np.asarray(x, np.float64)
    if x.size > nfft:
        raise ValueError(f"record_spectrum.nfft = {nfft}: a record of {x.size} samples is "
                         f"longer; accepted nfft >= the longest record")
    _, power = scipy.signal.periodogram(x, window="hann", nfft=nfft, detrend="constant",
                                        scaling="spectrum")
    power = power[1:]
    return power[:bins], max(float(power.sum()), np.finfo(np.float64).tiny)


def record_log_spectrum(x, nfft: int, bins: int, floor_db: float = -60.0) -> np.ndarray:
    """The log power spectrum of one whole record, float32 (bins,): ``record_spectrum``.

    :func:`record_power` (DC left out; bin k at k / nfft of the sampling rate,
    e.g. order k / 8 at 1024 samples per revolution and nfft = 8192), each bin
    in dB re the power of all bins but DC, floored at ``floor_db``, then
    scaled as :meth:`models.learned.cnn1d.WDCNN.log_spectrum` scales its input: 0 at
    the floor, 1 for a bin holding all the power.

    Raises
    ------
    ValueError
        If the record is longer than ``nfft`` samples.
    """
    return relative_log_spectrum(*record_power(x, nfft, bins), floor_db)


def relative_log_spectrum(power, total: float, floor_db: float = -60.0) -> np.ndarray:
    """:func:`record_log_spectrum` of a :func:`record_power` result (``power``, ``total``)."""
    db = 10.0 * np.log10(np.maximum(power / total, 10.0 ** (floor_db / 10.0)))
    return ((db - floor_db) / -floor_db).astype(np.float32)


def record_scalars(measured, names, load_torque: float | None = None,
                   reference=None) -> np.ndarray:
    """The ``scalars`` of one measured record, float64 (len(names),).

    Parameters
    ----------
    measured : array_like
        The record's IAS as measured, noise included [rad/s], in time, whole.
    names : sequence of str
        Names of :data:`SCALARS`: ``mean_speed`` (mean [rad/s]), ``log_rms``
        (``log10`` of the fluctuation's RMS [log10(rad/s)]; the RMS floored at
        1e-30 so a constant record gives a finite number), ``load_torque`` [N m],
        ``log_rms_re_reference`` (``log10`` of the fluctuation's RMS over its healthy
        reference's: a level that does not grow with speed, as ``log_rms`` does).
    load_torque : float, optional
        The record's load torque [N m]; needed for ``load_torque`` only.
    reference : array_like, optional
        The record's own healthy reference as measured [rad/s]; needed for
        ``log_rms_re_reference`` only.
    """
    x = np.asarray(measured, dtype=np.float64)
    out = []
    for name in check_scalars(names):
        if name == "mean_speed":
            out.append(x.mean())
        elif name == "log_rms":
            out.append(np.log10(max(float(x.std()), 1e-30)))
        elif name == "log_rms_re_reference":
            if reference is None:
                raise ValueError("scalars = [..., 'log_rms_re_reference']: needs each "
                                 "record's healthy reference (data.healthy_reference=stored)")
            ref = float(np.asarray(reference, np.float64).std())
            out.append(np.log10(max(float(x.std()), 1e-30) / max(ref, 1e-30)))
        else:
            if load_torque is None or not np.isfinite(load_torque):
                raise ValueError("scalars = [..., 'load_torque']: the records' load torque "
                                 "is not known (Records.operating is None)")
            out.append(float(load_torque))
    return np.asarray(out, np.float64)
