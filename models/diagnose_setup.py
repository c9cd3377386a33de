"""Deprecated path of :mod:`models.recordings.setup` (until the next release)."""

from models._deprecated import moved

moved("models.diagnose_setup", "models.recordings.setup")
