"""Deprecated path of :mod:`models.classical.trees` (until the next release)."""

from models._deprecated import moved

moved("models.trees", "models.classical.trees")
