"""Deprecated path of :mod:`models.learned.cnn1d` (until the next release)."""

from models._deprecated import moved

moved("models.cnn1d", "models.learned.cnn1d")
