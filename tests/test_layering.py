"""The packages' layering, checked on the source: forbidden imports and import circles.

Every module of the five packages is parsed, not imported, and every import statement counts: those at
the top, those inside functions (a function-level import hides a dependency, it does not remove it) and
those under ``if TYPE_CHECKING`` (a type-only circle still makes two modules know each other).

The rules: ``scenes`` is layouts as data and imports no
simulator, no env package and no learning code; ``factoring`` is env-agnostic and imports no env
package, project or third-party; the two env suites import neither each other nor the composition root
``factored_skills``; and no module reaches itself through imports.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass
from pathlib import Path

import networkx as nx
import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("scenes", "factoring", "minigrid_like", "kitchen_sim", "factored_skills")

# Import circles allowed to exist: none. (Kept as a named constant so a future, deliberate exception is
# visible here and checked to still exist.)
KNOWN_CYCLES: frozenset[tuple[str, ...]] = frozenset()

FORBIDDEN: dict[str, frozenset[str]] = {
    "scenes": frozenset(
        {"gymnasium", "pybullet", "minigrid", "minigrid_like", "kitchen_sim", "factoring", "factored_skills"}
    ),
    "factoring": frozenset(
        {"gymnasium", "pybullet", "minigrid", "minigrid_like", "kitchen_sim", "scenes", "factored_skills"}
    ),
    "minigrid_like": frozenset({"kitchen_sim", "factored_skills"}),
    "kitchen_sim": frozenset({"minigrid_like", "factored_skills"}),
}


@dataclass(frozen=True)
class Import:
    """One import statement's target, resolved to an absolute dotted name, and where it was written."""

    target: str
    path: Path
    line: int


def find_modules(root: Path, packages: tuple[str, ...]) -> dict[str, tuple[Path, bool]]:
    """Dotted module name -> (file, is a package ``__init__``) for every ``.py`` file of ``packages``."""
    modules: dict[str, tuple[Path, bool]] = {}
    for package in packages:
        for path in sorted((root / package).rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            is_package = parts[-1] == "__init__"
            if is_package:
                parts.pop()
            modules[".".join(parts)] = (path, is_package)
    return modules


def imports_of(path: Path, module: str, is_package: bool) -> list[Import]:
    """Every import in the file, wherever it is written, with relative imports made absolute.

    ``from a import b`` gives the target ``a.b``: the module ``a.b`` if there is one, else the name ``b``
    of module ``a`` (:func:`_owner` tells them apart).
    """
    package = module if is_package else module.rpartition(".")[0]
    found: list[Import] = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(node, ast.Import):
            found.extend(Import(alias.name, path, node.lineno) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join([*anchor, base] if base else anchor)
            found.extend(Import(f"{base}.{alias.name}", path, node.lineno) for alias in node.names)
    return found


def _owner(target: str, modules: dict[str, tuple[Path, bool]]) -> str | None:
    """The longest dotted prefix of ``target`` that is one of ``modules`` (None: outside the project)."""
    parts = target.split(".")
    for end in range(len(parts), 0, -1):
        name = ".".join(parts[:end])
        if name in modules:
            return name
    return None


def import_graph(root: Path, packages: tuple[str, ...]) -> nx.DiGraph:
    """Module -> imported project module, each edge carrying the first line that imports it."""
    modules = find_modules(root, packages)
    graph = nx.DiGraph()
    for module, (path, is_package) in modules.items():
        graph.add_node(module)
        for imported in imports_of(path, module, is_package):
            target = _owner(imported.target, modules)
            if target is not None and target != module and not graph.has_edge(module, target):
                graph.add_edge(module, target, where=f"{path.relative_to(root)}:{imported.line}")
    return graph


def import_circles(graph: nx.DiGraph) -> set[tuple[str, ...]]:
    """Every elementary circle, rotated to start at its smallest module so each is reported once."""
    circles = set()
    for cycle in nx.simple_cycles(graph):
        start = cycle.index(min(cycle))
        circles.add(tuple(cycle[start:] + cycle[:start]))
    return circles


def describe(graph: nx.DiGraph, circle: tuple[str, ...]) -> str:
    steps = zip(circle, circle[1:] + circle[:1], strict=True)
    return " -> ".join(f"{a} ({graph.edges[a, b]['where']})" for a, b in steps) + f" -> {circle[0]}"


@pytest.fixture(scope="module")
def graph() -> nx.DiGraph:
    return import_graph(ROOT, PACKAGES)


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_a_package_imports_nothing_it_must_not(package: str) -> None:
    modules = find_modules(ROOT, (package,))
    assert modules, f"no modules found under {ROOT / package}"
    bad = [
        f"{path.relative_to(ROOT)}:{imported.line}: {imported.target}"
        for module, (path, is_package) in modules.items()
        for imported in imports_of(path, module, is_package)
        if imported.target.split(".")[0] in FORBIDDEN[package]
    ]
    assert not bad, f"{package} must not import {sorted(FORBIDDEN[package])}:\n" + "\n".join(sorted(set(bad)))


def test_no_import_circles_beyond_the_known_ones(graph: nx.DiGraph) -> None:
    new = import_circles(graph) - KNOWN_CYCLES
    assert not new, "import circles:\n" + "\n".join(describe(graph, c) for c in sorted(new))


def test_every_known_circle_still_exists(graph: nx.DiGraph) -> None:
    gone = KNOWN_CYCLES - import_circles(graph)
    assert not gone, f"these circles are gone, delete them from KNOWN_CYCLES: {sorted(gone)}"


def test_the_graph_sees_function_level_and_relative_imports(tmp_path: Path) -> None:
    package = tmp_path / "pkg"
    (package / "sub").mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "sub" / "__init__.py").write_text("from . import leaf\n")
    (package / "sub" / "leaf.py").write_text("def f():\n    from ..top import g\n    return g\n")
    (package / "top.py").write_text("import os\nfrom pkg.sub.leaf import f as g\n")
    graph = import_graph(tmp_path, ("pkg",))
    assert set(graph.edges) == {
        ("pkg.sub", "pkg.sub.leaf"),
        ("pkg.sub.leaf", "pkg.top"),
        ("pkg.top", "pkg.sub.leaf"),
    }
    assert import_circles(graph) == {("pkg.sub.leaf", "pkg.top")}
    assert describe(graph, ("pkg.sub.leaf", "pkg.top")).startswith("pkg.sub.leaf (pkg/sub/leaf.py:2) -> ")


def test_the_project_graph_holds_the_expected_edges(graph: nx.DiGraph) -> None:
    assert graph.has_edge("scenes.grid_sampler", "scenes.grid_rules")
    assert graph.has_edge("factoring.smdp", "factoring.execution")
    assert all(graph.has_node(package) for package in PACKAGES)


#: A suite's experiments reach nothing of the other suite, directly or through the framework they share.
SUITE_EXPERIMENTS: dict[str, tuple[str, ...]] = {
    "factored_skills.experiments.kitchen": ("minigrid_like", "factored_skills.experiments.grid"),
    "factored_skills.experiments.grid": ("kitchen_sim", "factored_skills.experiments.kitchen"),
}


@pytest.mark.parametrize("suite", sorted(SUITE_EXPERIMENTS))
def test_a_suites_experiments_reach_nothing_of_the_other_suite(graph: nx.DiGraph, suite: str) -> None:
    starts = [m for m in graph if m == suite or m.startswith(suite + ".")]
    assert starts, f"no modules under {suite}"
    reached = set().union(*(nx.descendants(graph, m) for m in starts))
    bad = sorted(
        m for m in reached for banned in SUITE_EXPERIMENTS[suite] if m == banned or m.startswith(banned + ".")
    )
    assert not bad, f"{suite} reaches {bad}"


def test_the_kitchen_run_loads_no_grid_module() -> None:
    """What an import really loads (the graph above reads the source; this runs it)."""
    import subprocess
    import sys

    code = (
        "import sys, factored_skills.experiments.kitchen.run, factored_skills.experiments.kitchen.cross_task; "
        "print([m for m in sys.modules if m.startswith(('minigrid_like', 'factored_skills.experiments.grid'))])"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert done.stdout.strip() == "[]", done.stdout


def test_only_the_bullet_module_imports_pybullet() -> None:
    """PyBullet prints a build banner when imported; kitchen_sim.bullet imports it with the banner muted, so
    every other module must take ``p`` from there (whatever order an import sorter puts imports in)."""
    modules = find_modules(ROOT, PACKAGES)
    bad = [
        f"{path.relative_to(ROOT)}:{imported.line}"
        for module, (path, is_package) in modules.items()
        if module != "kitchen_sim.bullet"
        for imported in imports_of(path, module, is_package)
        if imported.target.split(".")[0] == "pybullet"
    ]
    assert not bad, "import pybullet through kitchen_sim.bullet:\n" + "\n".join(bad)
