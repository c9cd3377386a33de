"""Deprecated path of :mod:`models.learned.training` (until the next release)."""

from models._deprecated import moved

moved("models.training", "models.learned.training")
