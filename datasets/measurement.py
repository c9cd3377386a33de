"""The loader's measurement: a stored record's true IAS as its unit's encoder reads it.

A dataset file stores the true carrier IAS (``signals``, ``references``). The
measured IAS is made when it is read, from what the file holds: the encoder of its
stored config (``dataset.encoder``, a :class:`sim.encoder.Encoder`), its unit's
encoder (``records/unit``: the line errors and the angle the disc is mounted at, each
drawn once per unit, :func:`datasets.units.unit_line_errors` and
:func:`datasets.units.unit_mounting_angle`) and the record's jitter seed
(``records/encoder_seed``, or ``records/reference_encoder_seed`` for its reference):

    sim.encoder.measure(ias, fs, encoder, line_errors=<the unit's>,
                        rng=numpy.random.default_rng(encoder_seed), theta0=theta0)

with ``theta0`` the carrier's angle at the record's start from the disc's line 0: the
disc's mounting angle plus the carrier's nominal angle at the end of the settle time,
``nominal_speed * settle_time`` (the settle transient's own angle, a few 1e-5 rad, is
left out), modulo 2 pi. So a unit's line errors meet the gearbox at the same angles in
every record it has, and the counter's phase to the pulses follows the record.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .encoder_config import encoder_of


@dataclass
class FileEncoder:
    """The measurement chain of one dataset file.

    Parameters
    ----------
    config : datasets.schema.GenerateConfig
        The file's stored config (:func:`datasets.healthy_reference.stored_config`).
    """

    config: object
    encoder: object = field(init=False)
    _line_errors: dict = field(init=False, default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        self.encoder = encoder_of(self.config)
        if self.encoder is None:
            raise ValueError("measure = True: the file's config has no dataset.encoder "
                             "(null); accepted files made with an encoder")
        if self.encoder.output != "time":
            raise ValueError(f"measure = True: the file's dataset.encoder.output is "
                             f"{self.encoder.output!r}; accepted 'time' (records at fs; the "
                             "order domain is the loader's order_domain option)")

    @classmethod
    def of_file(cls, path) -> FileEncoder:
        """The measurement chain of a dataset file (schema 2, made with an encoder)."""
        from .healthy_reference import stored_config

        try:
            config = stored_config(Path(path))
        except Exception as err:  # a file without a generator config (synthetic, foreign)
            raise ValueError(f"measure = True: {path} holds no generator config the encoder "
                             f"can be read from ({type(err).__name__}: {err})") from None
        return cls(config)

    def line_errors(self, unit: int) -> np.ndarray:
        """The line errors of a unit's encoder [rad] (drawn once, then kept)."""
        from .units import unit_line_errors

        unit = int(unit)
        if unit not in self._line_errors:
            self._line_errors[unit] = unit_line_errors(self.config, unit)
        return self._line_errors[unit]

    def theta0(self, unit: int, nominal_speed: float) -> float:
        """The carrier's angle from line 0 at the record's start [rad]."""
        from .units import unit_mounting_angle

        settle = self.config.base_case().signal.settle_time
        return float((unit_mounting_angle(self.config, int(unit))
                      + nominal_speed * settle) % (2 * math.pi))

    def measure(self, ias, fs: float, unit: int, nominal_speed: float,
                encoder_seed: int) -> np.ndarray:
        """The measured IAS [rad/s] of a record's true IAS ``ias`` at ``fs`` [Hz]."""
        from sim.encoder import measure

        m = measure(ias, fs, self.encoder, line_errors=self.line_errors(unit),
                    rng=np.random.default_rng(int(encoder_seed)),
                    theta0=self.theta0(unit, nominal_speed))
        return m.ias
