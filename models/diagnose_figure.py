"""Deprecated path of :mod:`models.recordings.figure` (until the next release)."""

from models._deprecated import moved

moved("models.diagnose_figure", "models.recordings.figure")
