"""Deprecated path of :mod:`models.classical.coherence` (until the next release)."""

from models._deprecated import moved

moved("models.coherence", "models.classical.coherence")
