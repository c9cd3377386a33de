"""Noise at a sensor's floor: the healthy gearbox's IAS fluctuation power at each condition.

:func:`datasets.features.add_noise` sets white noise at an SNR on each
record's own fluctuation power, as the bearing-diagnosis literature does.
That noise grows with the faults a record holds: an inner-race spall raises a
benchmark record's fluctuation power by a median of 24 dB over the healthy
gearbox's at its condition (race wavinesses by 2-4 dB), so at "0 dB" the
faults beside a spall sit under noise 24 dB stronger than the same faults
alone. A sensor's noise (an encoder's quantisation and jitter) does not
depend on the faults. :class:`NoiseFloor` gives the power to set the SNR on
instead, the same for every record at a condition: the variance of the
healthy gearbox's carrier IAS there, simulated from the data file's stored
config as :mod:`datasets.healthy_reference` simulates its baseline (no record
is read, so no split's labels or signals enter it).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from .healthy_reference import file_conditions, healthy_ias, join_conditions, stored_config

NOISE_ON = ("record", "healthy")
"""What an SNR is set on: each record's own fluctuation power, or :class:`NoiseFloor`'s."""


@dataclass(frozen=True)
class NoiseFloor:
    """The healthy gearbox's IAS fluctuation power at each operating condition.

    Parameters
    ----------
    conditions : array_like
        (m, 2) input speed [rpm] and load torque [N m] of each condition.
    powers : array_like
        (m,) the healthy carrier IAS's variance there [(rad/s)^2].
    """

    conditions: np.ndarray
    powers: np.ndarray

    def __post_init__(self):
        conditions = np.asarray(self.conditions, np.float64).reshape(-1, 2)
        powers = np.asarray(self.powers, np.float64).reshape(-1)
        if powers.shape != (len(conditions),) or not np.all(powers > 0):
            raise ValueError(f"noise floor: {powers.size} powers for {len(conditions)} "
                             "conditions; accepted one positive power [(rad/s)^2] each")
        object.__setattr__(self, "conditions", conditions)
        object.__setattr__(self, "powers", powers)

    @classmethod
    def of_file(cls, path) -> NoiseFloor:
        """Simulate the healthy gearbox of a data file's stored config at every condition
        its records hold.

        Raises
        ------
        ValueError
            For more than :data:`datasets.healthy_reference.MAX_CONDITIONS`
            conditions (draw them on a grid: ``operating.levels > 0``).
        """
        conditions = file_conditions(path, "noise floor")
        config = stored_config(path)
        powers = [np.var(np.asarray(healthy_ias(config, speed, load)[0], np.float64))
                  for speed, load in conditions]
        return cls(conditions, powers)

    @classmethod
    def of_files(cls, paths) -> NoiseFloor:
        """:meth:`of_file` of each file, joined.

        Raises
        ------
        ValueError
            For files whose healthy gearboxes differ at a condition both hold.
        """
        from .splits import as_paths

        floors = [cls.of_file(path) for path in as_paths(paths)]
        return cls(*join_conditions([(f.conditions, f.powers) for f in floors],
                                    lambda a, b: np.isclose(a, b, rtol=1e-6), "noise floor"))

    def at(self, operating) -> np.ndarray:
        """The power [(rad/s)^2] at each record's condition, (n,) for ``operating`` (n, 2).

        Raises
        ------
        ValueError
            For a condition the floor does not hold, naming it.
        """
        operating = np.asarray(operating, np.float64).reshape(-1, 2)
        same = np.all(np.isclose(operating[:, None, :], self.conditions[None, :, :],
                                 rtol=1e-9, atol=1e-9), axis=2)
        missing = np.flatnonzero(~same.any(axis=1))
        if missing.size:
            speed, load = operating[missing[0]]
            raise ValueError(f"operating condition ({speed:g} rpm, {load:g} N m): the noise "
                             f"floor holds none; accepted one of its {len(self.conditions)} "
                             "conditions (NoiseFloor.of_file of the records' own file)")
        return self.powers[same.argmax(axis=1)]


NOISE_CUT_FACTOR = 4.0
"""The schema-2.1 benchmark's cut, in multiples of the speed loop's bandwidth
(docs/benchmark/DEFINITION_2_1.md): above it a healthy record's fluctuation is the
gearbox's own vibration, not the speed control's wander."""


def noise_cut_hz(paths, factor: float = NOISE_CUT_FACTOR) -> float:
    """The cut [Hz] of the vibration noise axis: ``factor`` times the speed loop's
    bandwidth of the files' nominal gearbox (``gearbox.speed_control_bandwidth`` of
    their stored config; one value for every file).

    Raises
    ------
    ValueError
        For a factor below 1 (a cut inside the speed loop's band), files of different
        bandwidths, or a file whose config holds none.
    """
    import h5py
    from omegaconf import OmegaConf

    if not (isinstance(factor, (int, float)) and not isinstance(factor, bool)
            and math.isfinite(factor) and factor >= 1):
        raise ValueError(f"noise_cut_factor = {factor!r}: accepted a number >= 1 (times the "
                         "speed loop's bandwidth; below it the cut falls inside the loop's "
                         "band, where the speed control's wander is)")
    bandwidths = set()
    for path in [paths] if isinstance(paths, (str, os.PathLike)) else paths:
        with h5py.File(path, "r") as f:
            config = OmegaConf.create(f.attrs["config"]) if "config" in f.attrs else None
        value = None if config is None else OmegaConf.select(
            config, "gearbox.speed_control_bandwidth")
        if value is None:
            raise ValueError(f"{path}: its stored config holds no "
                             "gearbox.speed_control_bandwidth, which the cut is set on")
        bandwidths.add(float(value))
    if len(bandwidths) != 1:
        raise ValueError(f"the files' speed loops differ ({sorted(bandwidths)} Hz): accepted "
                         "files of one nominal gearbox")
    return factor * bandwidths.pop()
