"""Deprecated path of :mod:`models.classical.line_test` (until the next release)."""

from models._deprecated import moved

moved("models.line_test", "models.classical.line_test")
