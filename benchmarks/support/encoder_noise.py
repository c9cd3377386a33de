"""An encoder's own noise on the schema-2.1 benchmark's noise axis, and its variants.

The benchmark sets its SNR on the gearbox's vibration: the power of a record's true
healthy reference above a cut (4 times the speed loop's bandwidth,
:func:`datasets.noise_floor.noise_cut_hz`; :func:`datasets.features.vibration_power`,
docs/benchmark/DEFINITION_2_1.md). An encoder adds noise of its own, the measured IAS
less the true one: :func:`encoder_noise` gives its rms above the cut and the SNR it
sits at on that axis. :func:`file_encoder_with` measures a file's records through
another encoder than the file's own, as the file's own measures them (its units' line
errors and mounting angles, each record's jitter seeds). Used by
``benchmarks/encoder_axis.py`` and ``experiments/encoder_noise_level.py``.
"""

from __future__ import annotations

import dataclasses

import numpy as np


def encoder_noise(true_ias, measured_ias, reference, fs: float, cut_hz: float
                  ) -> tuple[np.ndarray, np.ndarray]:
    """The encoder's noise (measured less true IAS, last axis) above ``cut_hz`` [Hz].

    Returns
    -------
    (rms, snr_db) : (ndarray, ndarray)
        Each row's noise rms above the cut [rad/s], and ``10 log10(P_reference /
        P_noise)`` [dB], both powers above the cut (the noise axis: ``reference`` is the
        true healthy reference the SNR is set on).
    """
    from datasets.features import vibration_power

    noise = vibration_power(np.asarray(measured_ias, np.float64)
                            - np.asarray(true_ias, np.float64), fs, cut_hz)
    return np.sqrt(noise), 10 * np.log10(vibration_power(reference, fs, cut_hz) / noise)


def equivalent_snr_db(true_ias, measured_ias, reference, fs: float, cut_hz: float) -> float:
    """One record's encoder noise as an SNR on the vibration axis [dB] (:func:`encoder_noise`)."""
    return float(encoder_noise(true_ias, measured_ias, reference, fs, cut_hz)[1])


def file_encoder_with(file_encoder, encoder):
    """A file's measurement chain (:class:`datasets.measurement.FileEncoder`) with another
    encoder (a :class:`sim.encoder.Encoder`): the file's config with that encoder as its
    ``dataset.encoder``, so that each unit's line errors are that encoder's, drawn from the
    unit's own stream (:func:`datasets.units.unit_line_errors`: the same pattern scaled for
    another rms, a new draw for another line count), its disc mounted at the unit's angle,
    each record's jitter from its own seed. Its :meth:`~FileEncoder.settings` name the
    encoder, so :func:`datasets.measurement.measure_file`'s cache keys it apart."""
    from datasets.measurement import FileEncoder

    config = file_encoder.config
    dataset = dataclasses.replace(config.dataset, encoder=dataclasses.asdict(encoder))
    return FileEncoder(dataclasses.replace(config, dataset=dataset))
