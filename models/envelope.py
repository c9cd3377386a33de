"""Deprecated path of :mod:`models.classical.envelope` (until the next release)."""

from models._deprecated import moved

moved("models.envelope", "models.classical.envelope")
