"""models/ by job: the subpackages import in their order, the old module paths warn and
give the new modules, and the two commands keep their paths without a warning."""

from __future__ import annotations

import ast
import importlib
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

from tests.test_import_graph import import_graph

ROOT = Path(__file__).resolve().parents[2]
MODELS = ROOT / "models"
MOVED = {
    "models.cnn1d": "models.learned.cnn1d",
    "models.cnn_diagnoser": "models.learned.cnn_diagnoser",
    "models.training": "models.learned.training",
    "models.checkpoint": "models.learned.checkpoint",
    "models.calibration": "models.learned.calibration",
    "models.cnn_ensemble": "models.learned.cnn_ensemble",
    "models.coherence": "models.classical.coherence",
    "models.envelope": "models.classical.envelope",
    "models.trees": "models.classical.trees",
    "models.line_test": "models.classical.line_test",
    "models.diagnose_setup": "models.recordings.setup",
    "models.diagnose_figure": "models.recordings.figure",
    "models.rig_classifier": "models.rig.classifier",
}
"""Each old module path and the module it is now."""
COMMANDS = {"models.diagnose": "models.recordings.diagnose",
            "models.predict": "models.recordings.predict"}
"""The commands, kept at their paths without a warning."""
LAYERS = {"classical": {"classical"}, "learned": {"learned"},
          "rig": {"rig", "classical"}, "recordings": {"recordings", "classical", "learned", "rig"}}
"""The subpackages each subpackage may import (all may import the top modules)."""
TOP = {"models.base", "models.metrics", "models.errors"}


def _forget(monkeypatch, name: str) -> None:
    """Import ``name`` afresh: a module warns once, when it is first imported."""
    monkeypatch.delitem(sys.modules, name, raising=False)
    parent, _, child = name.rpartition(".")
    monkeypatch.delattr(importlib.import_module(parent), child, raising=False)


@pytest.mark.parametrize("old, new", MOVED.items())
def test_an_old_path_warns_and_is_the_new_module(monkeypatch, old, new):
    _forget(monkeypatch, old)
    with pytest.warns(DeprecationWarning, match=rf"^{old} is deprecated .*: import {new}$"):
        module = importlib.import_module(old)
    assert module is importlib.import_module(new)
    assert getattr(importlib.import_module("models"), old.rpartition(".")[2]) is module


def test_a_name_imported_from_an_old_path_is_the_new_ones_and_the_importer_is_warned(
        monkeypatch):
    _forget(monkeypatch, "models.trees")
    with pytest.warns(DeprecationWarning) as caught:
        from models.trees import TreeDiagnoser
    from models.classical.trees import TreeDiagnoser as new

    assert TreeDiagnoser is new
    ours = [w for w in caught if "models.trees is deprecated" in str(w.message)]
    assert [Path(w.filename) for w in ours] == [Path(__file__)]  # this line, not the shim


def test_the_old_readers_module_names_resolve_with_a_warning(monkeypatch):
    import models.recordings as package
    from models.recordings import read

    monkeypatch.delitem(vars(package), "read_recording", raising=False)
    with pytest.warns(DeprecationWarning, match="import it from models.recordings.read"):
        from models.recordings import read_recording
    assert read_recording is read.read_recording
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        package.nothing  # noqa: B018


@pytest.mark.parametrize("old, new", COMMANDS.items())
def test_a_command_module_offers_its_new_modules_names_without_a_warning(old, new):
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        command = importlib.import_module(old)
    module = importlib.import_module(new)
    assert command.__all__ == module.__all__
    assert all(getattr(command, name) is getattr(module, name) for name in module.__all__)


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_python_m_runs_the_command_without_a_deprecation_warning(command):
    run = subprocess.run([sys.executable, "-W", "error::DeprecationWarning", "-m", command,
                          "--help"], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert run.stdout.startswith(f"usage: python -m {command} ")
    assert "Warning" not in run.stderr, run.stderr


def test_the_subpackages_import_in_their_order():
    """Beside having no cycle (tests/test_import_graph.py): the top modules import none of
    the subpackages, and each subpackage only those below it."""
    graph = import_graph(["models"])
    assert {"models.recordings.predict", "models.classical.line_test"} <= set(graph)
    for module, imported in sorted(graph.items()):
        group = module.split(".")[1] if module.count(".") >= 2 else None
        for other in imported:
            other_group = other.split(".")[1] if other.count(".") >= 2 else None
            if module in TOP:
                assert other in TOP, f"{module} imports {other}"
            elif group in LAYERS and other_group is not None:
                assert other_group in LAYERS[group], f"{module} imports {other}"


def _python_files():
    yield from ROOT.glob("*.py")
    for folder in ("models", "sim", "datasets", "reproduction", "benchmarks", "experiments",
                   "tests"):
        yield from (ROOT / folder).rglob("*.py")


def test_the_project_imports_no_old_path():
    old = {m.rpartition(".")[2] for m in MOVED}
    read_names = set(importlib.import_module("models.recordings")._READ)
    found = []
    for path in _python_files():
        if path == Path(__file__) or path.parent == MODELS and f"models.{path.stem}" in MOVED:
            continue  # the shims, and the tests of the old paths
        for node in ast.walk(ast.parse(path.read_text())):
            names = {a.name for a in getattr(node, "names", ())}
            if isinstance(node, ast.Import):
                used = names & set(MOVED)
            elif isinstance(node, ast.ImportFrom) and not node.level:
                used = ({node.module} & set(MOVED)
                        | {f"models.{n}" for n in names & old if node.module == "models"}
                        | {f"models.recordings.{n}" for n in names & read_names
                           if node.module == "models.recordings"})
            else:
                continue
            found += [f"{path.relative_to(ROOT)}:{node.lineno}: {m}" for m in sorted(used)]
    assert not found, found
