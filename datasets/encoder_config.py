"""The generator's encoder, built from its config's ``dataset.encoder``.

Below :mod:`datasets.schema` (which validates the encoder with the rest of a config),
:mod:`datasets.units` (a unit's line errors) and :mod:`datasets.measurement`, so each
imports it and none of them another for it.
"""

from __future__ import annotations

from dataclasses import fields

from sim import ParameterError
from sim.parameters import _require


def build_encoder(values: dict):
    """A ``sim.encoder.Encoder`` of the mapping, errors named ``dataset.encoder.<field>``.

    Raises
    ------
    sim.ParameterError
        For a field ``sim.encoder.Encoder`` lacks, or a value it refuses.
    """
    from sim.encoder import Encoder  # scipy: only for a config with an encoder

    allowed = {f.name for f in fields(Encoder)}
    unknown = set(values) - allowed
    _require(not unknown, "dataset.encoder", sorted(unknown),
             f"fields of sim.encoder.Encoder: {sorted(allowed)}")
    try:
        return Encoder(**values)
    except (ParameterError, TypeError, ValueError) as err:
        raise ParameterError(in_dataset(str(err))) from None


def in_dataset(message: str) -> str:
    """An encoder's error message, its field named as the generator's config names it."""
    if message.startswith("encoder."):
        return "dataset." + message
    return message if message.startswith("dataset.") else f"dataset.encoder: {message}"


def encoder_of(config):
    """The ``sim.encoder.Encoder`` of a :class:`datasets.schema.GenerateConfig`, or None
    (the true IAS is served)."""
    if config.dataset.encoder is None:
        return None
    return build_encoder(config.dataset.encoder)
