"""Deprecated path of :mod:`models.learned.cnn_diagnoser` (until the next release)."""

from models._deprecated import moved

moved("models.cnn_diagnoser", "models.learned.cnn_diagnoser")
