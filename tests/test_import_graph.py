"""Imports run one way: no module of a package imports, through any chain, itself.

The graph is read from the source (``ast``), every ``import`` statement counted, those
inside functions too: a function-level import that dodges a cycle at import time is a
cycle all the same (the two modules cannot be understood, or moved, apart). Only the
modules an import statement names are edges; a package's ``__init__`` that a submodule's
import runs first is not, nor what ``importlib.import_module`` loads.

:func:`import_cycles` takes the packages whose graph to read, so another package joins
the check by its name in :data:`CHECKED`.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CHECKED = ("sim", "datasets", "models")
"""Packages that must have no import cycle (within them or through another package)."""
GRAPHED = ("sim", "datasets", "models")
"""Packages whose imports make the graph the cycles are looked for in."""


def _modules(packages, root: Path) -> dict[str, Path]:
    """``dotted name -> file`` of every module of ``packages`` (a package by its
    ``__init__``)."""
    out = {}
    for package in packages:
        for path in sorted((root / package).rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            out[".".join(parts)] = path
    return out


def _imported(node: ast.AST, module: str, is_package: bool, known: set[str]) -> set[str]:
    """The modules of ``known`` an import statement ``node`` of ``module`` names."""
    if isinstance(node, ast.Import):
        names = [alias.name for alias in node.names]
    elif isinstance(node, ast.ImportFrom):
        if node.level:
            base = module.split(".")
            base = base[:len(base) - node.level + (1 if is_package else 0)]
            stem = ".".join(base + ([node.module] if node.module else []))
        else:
            stem = node.module
        # `from a import b` imports a.b when that is a module, else a (and b from it)
        names = [f"{stem}.{alias.name}" if f"{stem}.{alias.name}" in known else stem
                 for alias in node.names]
    else:
        return set()
    out = set()
    for name in names:
        while name and name not in known:  # `import a.b.c` of a non-module c: a.b
            name = name.rpartition(".")[0]
        if name:
            out.add(name)
    return out


def import_graph(packages, root: Path = ROOT) -> dict[str, set[str]]:
    """``module -> the modules it imports`` among the modules of ``packages``, from every
    import statement, at module level or in a function."""
    modules = _modules(packages, root)
    known = set(modules)
    graph = {}
    for name, path in modules.items():
        tree = ast.parse(path.read_text(), filename=str(path))
        is_package = path.name == "__init__.py"
        graph[name] = set().union(*(_imported(node, name, is_package, known)
                                    for node in ast.walk(tree))) - {name}
    return graph


def _strongly_connected(graph: dict[str, set[str]]) -> list[list[str]]:
    """Tarjan's strongly connected components of more than one module."""
    index, low, stack, on_stack, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def _shortest_loop(graph: dict[str, set[str]], start: str, within: set[str]) -> list[str]:
    """The shortest chain of imports from ``start`` back to itself inside ``within``."""
    paths, seen = [[start]], {start}
    while paths:
        longer = []
        for path in paths:
            for w in sorted(graph[path[-1]] & within):
                if w == start:
                    return path + [start]
                if w not in seen:
                    seen.add(w)
                    longer.append(path + [w])
        paths = longer
    return []


def import_cycles(packages, root: Path = ROOT) -> list[list[str]]:
    """The import cycles among the modules of ``packages``.

    Parameters
    ----------
    packages : sequence of str
        Top-level packages (folders of ``root``) whose modules and imports make the graph.
    root : Path
        The folder holding them.

    Returns
    -------
    list of list of str
        One cycle for each set of modules that import each other, through any chain: the
        shortest loop of imports from its first module, ``[a, b, ..., a]``. Empty when the
        imports run one way.
    """
    graph = import_graph(packages, root)
    return [_shortest_loop(graph, component[0], set(component))
            for component in _strongly_connected(graph)]


def _describe(cycles) -> str:
    return "\n".join(" -> ".join(cycle) for cycle in cycles)


@pytest.mark.parametrize("package", CHECKED)
def test_package_imports_run_one_way(package):
    cycles = [cycle for cycle in import_cycles(GRAPHED)
              if any(m == package or m.startswith(f"{package}.") for m in cycle)]
    assert not cycles, f"import cycles through {package}/:\n{_describe(cycles)}"


def test_import_cycles_finds_function_level_and_relative_imports(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("from importlib import import_module\n")
    (pkg / "a.py").write_text("from .b import f\n")
    (pkg / "b.py").write_text("def f():\n    from . import a\n    return a\n")
    (pkg / "c.py").write_text("import pkg.sub.d\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "d.py").write_text("from ..c import x\nfrom pkg import a\n")
    (pkg / "e.py").write_text("from pkg.a import f\nimport os\n")
    assert import_cycles(["pkg"], tmp_path) == [["pkg.a", "pkg.b", "pkg.a"],
                                               ["pkg.c", "pkg.sub.d", "pkg.c"]]
    (pkg / "b.py").write_text("def f():\n    return 1\n")
    (pkg / "sub" / "d.py").write_text("from pkg import a\n")
    assert import_cycles(["pkg"], tmp_path) == []
