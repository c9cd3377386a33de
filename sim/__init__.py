"""Lumped-parameter dynamic model of a planetary gearbox with faulty planet bearings.

Public face: parameters (:class:`Case` and its parts, :class:`Fault`,
:data:`PARTS`), the named bearings (:data:`NAMED_BEARINGS`, :func:`named_bearing`),
:func:`simulate` (one record) and :func:`simulate_batch` (many records of one
structure integrated together), :func:`characteristic_frequencies`,
:func:`static_equilibrium`, :func:`bearing_load_distribution` and the modal
analysis in :mod:`sim.modal`; the bearing test rig (:class:`RigCase`,
:class:`Resonance`, :func:`simulate_rig`, :func:`load_rig` for the named rigs of
``configs/rig/``; :mod:`sim.rig`, docs/RIG.md).
"""

from .assembly import Model, build_model
from .batch import simulate_batch
from .bearings import NAMED_BEARINGS, NamedBearing, named_bearing
from .case import Case
from .integrate import SimulationError, SimulationResult, simulate
from .kinematics import (
                         CharacteristicFrequencies,
                         bearing_frequencies,
                         characteristic_frequencies,
                         required_sampling_rate,
)
from .parameters import (
                         AXES,
                         FAULT_KINDS,
                         PARTS,
                         Bearing,
                         Effects,
                         Fault,
                         Gearbox,
                         Operating,
                         ParameterError,
                         Signal,
)
from .rig import Resonance, RigCase, RigResult, load_rig, simulate_rig
from .static import bearing_load_distribution, static_equilibrium

__all__ = [
    "AXES", "FAULT_KINDS", "NAMED_BEARINGS", "PARTS", "Bearing", "Case",
    "CharacteristicFrequencies", "Effects",
    "Fault", "Gearbox", "Model", "NamedBearing", "Operating", "ParameterError", "Resonance",
    "RigCase", "RigResult", "Signal",
    "SimulationError", "SimulationResult", "bearing_frequencies", "bearing_load_distribution",
    "build_model", "characteristic_frequencies", "load_rig", "named_bearing",
    "required_sampling_rate", "simulate", "simulate_batch", "simulate_rig", "static_equilibrium",
]
