"""Diagnosers of compound planet-bearing faults, all with one fit / predict face.

The package by job: :mod:`models.base` (the fit / predict face) and :mod:`models.metrics`
(scoring) at the top, under :mod:`models.learned` (the 1D-CNN, its training loop,
checkpoints, calibration, ensemble), :mod:`models.classical` (coherence, envelope,
trees, the line test), :mod:`models.rig` (the rig classifier) and
:mod:`models.recordings` (reading and diagnosing a user's recording). Imports run one
way: ``recordings`` on ``learned``, ``rig`` and ``classical``; ``rig`` on
``classical``; all on the top modules (:mod:`models.errors` holds the
:class:`~models.errors.InputError` the line test and the readers share).

Public face (imported lazily, so that the classical diagnosers need no torch):

- the face: :class:`Records`, :class:`Diagnosis` (:mod:`models.base`);
- the diagnosers: :class:`CNNDiagnoser`, :class:`CNNEnsemble`,
  :class:`CoherenceDiagnoser` (the seed paper's method), :class:`EnvelopeDiagnoser`,
  :class:`TreeDiagnoser` (gradient-boosted trees on the fault families' line levels);
- scoring: :func:`evaluate`; calibration of the presence probabilities
  (:mod:`models.learned.calibration`): :func:`expected_calibration_error`,
  :func:`reliability_diagram`, :func:`fit_temperature`, :func:`apply_temperature`,
  :func:`calibration_report`;
- recordings: :func:`read_recording`, :func:`diagnose_file` (``python -m models.diagnose``).

The module paths before the subpackages (``models.trees``, ``models.cnn_diagnoser``,
...) still import, with a :class:`DeprecationWarning`, until the next release
(:mod:`models._deprecated`); ``python -m models.diagnose`` and ``python -m
models.predict`` keep their paths.
"""

from importlib import import_module

_PUBLIC = {
    "Records": "base", "Diagnosis": "base", "CNNDiagnoser": "learned.cnn_diagnoser",
    "CNNEnsemble": "learned.cnn_ensemble", "CoherenceDiagnoser": "classical.coherence",
    "EnvelopeDiagnoser": "classical.envelope", "TreeDiagnoser": "classical.trees",
    "evaluate": "metrics", "read_recording": "recordings.read",
    "diagnose_file": "recordings.diagnose",
    "expected_calibration_error": "learned.calibration",
    "reliability_diagram": "learned.calibration", "fit_temperature": "learned.calibration",
    "apply_temperature": "learned.calibration", "calibration_report": "learned.calibration",
}
__all__ = sorted(_PUBLIC)


def __getattr__(name: str):
    if name in _PUBLIC:
        return getattr(import_module(f".{_PUBLIC[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
