"""Deprecated path of :mod:`models.learned.calibration` (until the next release)."""

from models._deprecated import moved

moved("models.calibration", "models.learned.calibration")
