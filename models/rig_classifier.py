"""Deprecated path of :mod:`models.rig.classifier` (until the next release)."""

from models._deprecated import moved

moved("models.rig_classifier", "models.rig.classifier")
