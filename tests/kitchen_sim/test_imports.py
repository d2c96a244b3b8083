"""kitchen_sim's imports: no circles (function-level and typing-only imports count), no upward imports."""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx

import kitchen_sim
import scenes

PACKAGE = Path(kitchen_sim.__file__).resolve().parent


def _module_name(path: Path, root: Path, package: str) -> str:
    parts = path.relative_to(root).with_suffix("").parts
    return ".".join((package, *parts)).removesuffix(".__init__")


def _imports(path: Path) -> set[str]:
    """Every module ``path`` imports, anywhere in the file (function level and ``TYPE_CHECKING`` too)."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            assert node.level == 0, f"{path}: relative import"
            found.add(node.module)
            found.update(f"{node.module}.{alias.name}" for alias in node.names)
    return found


def _graph(root: Path, package: str) -> tuple[nx.DiGraph, dict[str, set[str]]]:
    modules = {_module_name(p, root, package): p for p in root.rglob("*.py")}
    graph = nx.DiGraph()
    everything = {}
    for name, path in modules.items():
        imported = _imports(path)
        everything[name] = imported
        graph.add_node(name)
        graph.add_edges_from((name, other) for other in imported if other in modules and other != name)
    return graph, everything


def test_kitchen_sim_has_no_import_circles():
    graph, _ = _graph(PACKAGE, "kitchen_sim")
    # A package's __init__ re-exporting its modules is not a circle of the modules themselves.
    graph.remove_edges_from([(a, b) for a, b in graph.edges if b.startswith(a + ".")])
    cycles = list(nx.simple_cycles(graph))
    assert cycles == [], f"import circles: {cycles}"
    assert graph.has_edge("kitchen_sim.domain", "kitchen_sim.options")  # the module-level import now
    assert "kitchen_sim.env" not in nx.descendants(graph, "kitchen_sim.domain")


def test_layering():
    _, imports = _graph(PACKAGE, "kitchen_sim")
    for module, imported in imports.items():
        upward = {m for m in imported if m.split(".")[0] in ("factored_skills", "minigrid_like")}
        assert not upward, f"{module} imports {upward}"
    scenes_root = Path(scenes.__file__).resolve().parent
    _, scene_imports = _graph(scenes_root, "scenes")
    for module, imported in scene_imports.items():
        banned = {m for m in imported if m.split(".")[0] in ("pybullet", "gymnasium", "kitchen_sim", "cv2")}
        assert not banned, f"{module} imports {banned}"
