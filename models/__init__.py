"""Diagnosers of compound planet-bearing faults, all with one fit / predict face.

Public face (imported lazily, so that the classical diagnosers need no torch):

- the face: :class:`Records`, :class:`Diagnosis` (:mod:`models.base`);
- the diagnosers: :class:`CNNDiagnoser`, :class:`CNNEnsemble`,
  :class:`CoherenceDiagnoser` (the seed paper's method), :class:`EnvelopeDiagnoser`,
  :class:`TreeDiagnoser` (gradient-boosted trees on the fault families' line levels);
- scoring: :func:`evaluate`; calibration of the presence probabilities
  (:mod:`models.calibration`): :func:`expected_calibration_error`,
  :func:`reliability_diagram`, :func:`fit_temperature`, :func:`apply_temperature`,
  :func:`calibration_report`;
- recordings: :func:`read_recording`, :func:`diagnose_file` (``python -m models.diagnose``).
"""

from importlib import import_module

_PUBLIC = {
    "Records": "base", "Diagnosis": "base", "CNNDiagnoser": "cnn_diagnoser",
    "CNNEnsemble": "cnn_ensemble", "CoherenceDiagnoser": "coherence",
    "EnvelopeDiagnoser": "envelope", "TreeDiagnoser": "trees", "evaluate": "metrics",
    "read_recording": "recordings",
    "diagnose_file": "diagnose", "expected_calibration_error": "calibration",
    "reliability_diagram": "calibration", "fit_temperature": "calibration",
    "apply_temperature": "calibration", "calibration_report": "calibration",
}
__all__ = sorted(_PUBLIC)


def __getattr__(name: str):
    if name in _PUBLIC:
        return getattr(import_module(f".{_PUBLIC[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
