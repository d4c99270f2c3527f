"""The architecture, checked from the source with the standard library's ``ast``.

- No import circle among the modules of ``src/uavplan``, counting imports inside functions.
- No import that runs up a floor: the model sits below the formats, the solvers below the
  experiments, the faces (output, CLI) on top.
- The algorithms never import plotting.
- No function over 120 lines (the kernels, in src/core, are split into named phases).
- No string dispatch: no module is imported by its name (``importlib.import_module``,
  ``__import__``) except by the plug-in loader, so every import is one the layering checks see.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from paths import REPOSITORY

SOURCE = REPOSITORY / "src"

#: The floors of the house: a module may import only from its own floor or the ones below.
FLOORS = (
    (0, ("uavplan.errors", "uavplan.version", "uavplan.processes", "uavplan._core", "uavplan.seeds")),
    (1, ("uavplan.instance", "uavplan.objectives", "uavplan.datasets", "uavplan.config", "uavplan.geodesy",
         "uavplan.model", "uavplan.aircraft")),
    (2, ("uavplan.flight", "uavplan.route", "uavplan.probability", "uavplan.policy", "uavplan.formats",
         "uavplan.verification")),
    (3, ("uavplan.solvers", "uavplan.plots", "uavplan.maps", "uavplan.simulation")),
    (4, ("uavplan.experiments", "uavplan.library", "uavplan.testing")),
    (5, ("uavplan.output", "uavplan.progress")),
    (6, ("uavplan.cli", "uavplan.bench")),
    (7, ("uavplan.__main__", "uavplan")),
)


def _floor(module: str) -> int:
    best, length = None, -1
    for floor, prefixes in FLOORS:
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > length:
                best, length = floor, len(prefix)
    assert best is not None, f"{module} is on no floor: add it to FLOORS"
    return best


#: Compiled modules (src/core, C++): on the ground floor, importing nothing of uavplan.
COMPILED = ("uavplan._core",)


def _modules() -> dict[str, Path]:
    found = {}
    for path in sorted((SOURCE / "uavplan").rglob("*.py")):
        parts = list(path.relative_to(SOURCE).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        found[".".join(parts)] = path
    return found


def _imports(module: str, path: Path, modules: dict[str, Path]) -> set[str]:
    """Every uavplan module ``module`` imports (module level and inside functions)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    targets = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                prefix = ".".join(base + ([node.module] if node.module else []))
            else:
                prefix = node.module or ""
            # "from package import submodule" imports the submodule.
            names = [f"{prefix}.{alias.name}" if f"{prefix}.{alias.name}" in (*modules, *COMPILED) else prefix
                     for alias in node.names]
        else:
            continue
        for name in names:
            while name and name not in modules and name not in COMPILED:
                name = name.rpartition(".")[0]
            if name.startswith("uavplan") and name != module:
                targets.add(name)
    return targets


@pytest.fixture(scope="module")
def graph():
    modules = _modules()
    return {**{module: _imports(module, path, modules) for module, path in modules.items()},
            **{module: set() for module in COMPILED}}


def test_no_import_circle(graph):
    # Tarjan's strongly connected components: any component of two or more is a circle.
    index, low, stack, on_stack, circles = {}, {}, [], set(), []

    def visit(node):
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for target in graph[node]:
            if target not in index:
                visit(target)
                low[node] = min(low[node], low[target])
            elif target in on_stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                circles.append(sorted(component))

    for node in graph:
        if node not in index:
            visit(node)
    assert circles == []


def test_no_import_runs_up_a_floor(graph):
    upward = [(module, target) for module, targets in graph.items() for target in targets
              if _floor(target) > _floor(module)]
    assert upward == []


def test_algorithms_never_import_plotting(graph):
    plotting = {"uavplan.plots", "uavplan.maps"}
    for module, path in _modules().items():
        if module.startswith("uavplan.solvers"):
            text = path.read_text(encoding="utf-8")
            assert "matplotlib" not in text and "plotly" not in text and "folium" not in text, module
            assert not (graph[module] & plotting), module


def test_no_function_over_120_lines():
    long = []
    for module, path in _modules().items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lines = node.end_lineno - node.lineno + 1
                if lines > 120:
                    long.append(f"{module}.{node.name}: {lines} lines")
    assert long == []


def test_the_checks_can_fail(tmp_path):
    """The walk sees a circle through an import inside a function, and an upward import."""
    modules = {"uavplan.route": tmp_path / "route.py", "uavplan.cli": tmp_path / "cli.py",
               "uavplan.instance": tmp_path / "instance.py"}
    modules["uavplan.route"].write_text("def f():\n    from .cli import main\n")
    modules["uavplan.cli"].write_text("from .route import f\n")
    modules["uavplan.instance"].write_text("import numpy\n")
    graph = {module: _imports(module, path, modules) for module, path in modules.items()}
    assert graph["uavplan.route"] == {"uavplan.cli"} and graph["uavplan.cli"] == {"uavplan.route"}
    assert _floor("uavplan.cli") > _floor("uavplan.route")


#: Where a module may be imported by its name: plug-ins, which are named by their users.
PLUGIN_LOADER = {("uavplan.solvers.registry", "_resolve")}


def _imports_by_name(tree: ast.AST) -> list[tuple[str, int]]:
    """(function, line) of each call that imports a module by a name computed at run time."""
    found = []

    def visit(node, function):
        for child in ast.iter_child_nodes(node):
            inner = child.name if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)) else function
            if isinstance(child, ast.Call):
                target = child.func
                name = target.attr if isinstance(target, ast.Attribute) else getattr(target, "id", "")
                if name in ("import_module", "__import__", "find_spec"):
                    found.append((function, child.lineno))
            visit(child, inner)

    visit(tree, "<module>")
    return found


def test_no_string_dispatch():
    offenders = []
    for module, path in _modules().items():
        for function, line in _imports_by_name(ast.parse(path.read_text(encoding="utf-8"))):
            if (module, function) not in PLUGIN_LOADER:
                offenders.append(f"{module}:{line} ({function})")
    assert offenders == []


def test_the_string_dispatch_check_can_fail():
    tree = ast.parse("import importlib\ndef load(name):\n    return importlib.import_module(name)\n"
                     "x = __import__('os')\n")
    assert _imports_by_name(tree) == [("load", 3), ("<module>", 4)]
