"""The module paths of ``models/`` before its subpackages, kept until the next release.

Each old path (``models/trees.py``, ...) is a module of one call to :func:`moved`:
importing it warns, a :class:`DeprecationWarning` naming the new path, and gives the
new module itself, so ``import models.trees``, ``from models.trees import
TreeDiagnoser`` and ``models.trees.TreeDiagnoser`` are the objects of
:mod:`models.classical.trees` (a monkeypatch through the old path reaches them too).
"""

from __future__ import annotations

import sys
import warnings
from importlib import import_module
from types import ModuleType


def moved(old: str, new: str) -> ModuleType:
    """Make the module ``old`` the module ``new``, warning its importer.

    Parameters
    ----------
    old : str
        The old module path, the shim's (``models.trees``).
    new : str
        Where the module lives now (``models.classical.trees``).

    Returns
    -------
    module
        The new module, now also ``sys.modules[old]``.
    """
    # stacklevel 3: past this function and the shim to the importer (the import
    # machinery's own frames are skipped by warnings)
    warnings.warn(f"{old} is deprecated and goes in the next release: import {new}",
                  DeprecationWarning, stacklevel=3)
    module = import_module(new)
    sys.modules[old] = module  # the import statement hands out what sys.modules holds
    return module
