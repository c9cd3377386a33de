"""Deprecated path of :mod:`models.learned.cnn_ensemble` (until the next release)."""

from models._deprecated import moved

moved("models.cnn_ensemble", "models.learned.cnn_ensemble")
