"""The import graph of ``simgrasp/``, read from the source: no cycle, and the rooms' direction.

Every ``import`` counts, a function's lazy import as much as a module's: a lazy import hides
a dependency, it does not remove it.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE_DIR = Path(__file__).resolve().parents[1] / "simgrasp"

#: Rooms that ``sim/`` (the world) must never import: everything that stands on it.
ABOVE_SIM = ("control", "bench", "analysis", "detector", "policies", "datagen", "cli")


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE_DIR.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path, modules: set[str]) -> tuple[set[str], set[str]]:
    """The simgrasp modules that ``path`` imports, and the other top-level packages."""
    inside, outside = set(), set()
    for node in ast.walk(ast.parse(path.read_text())):
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
        for name in names:
            if name.split(".")[0] != "simgrasp":
                outside.add(name.split(".")[0])
            elif name in modules:
                inside.add(name)
    return inside, outside


def _graph() -> tuple[dict[str, set[str]], dict[str, set[str]]]:
    files = {_module_name(p): p for p in PACKAGE_DIR.rglob("*.py")}
    modules = set(files)
    graph, external = {}, {}
    for name, path in files.items():
        inside, outside = _imports(path, modules)
        # A package's __init__ importing its own modules is a re-export, not a dependency.
        graph[name] = {m for m in inside if m != name and not m.startswith(f"{name}.")}
        external[name] = outside
    return graph, external


GRAPH, EXTERNAL = _graph()


def _reachable(start: str) -> set[str]:
    seen, todo = set(), [start]
    while todo:
        for nxt in GRAPH.get(todo.pop(), ()):
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return seen


def test_the_graph_was_read():
    assert len(GRAPH) > 80
    assert "simgrasp.sim.robot" in GRAPH["simgrasp.control.ik"]


def test_no_module_imports_itself_through_others():
    cycles = sorted(m for m in GRAPH if m in _reachable(m) and not m.endswith("simgrasp"))
    # Packages (their __init__) re-export their modules; a cycle through one of them is
    # still a cycle of the modules, so only module files are reported.
    assert cycles == [], f"modules on an import cycle: {cycles}"


@pytest.mark.parametrize("module", sorted(m for m in GRAPH if m.startswith("simgrasp.sim")))
def test_sim_imports_nothing_that_stands_on_it(module):
    upward = sorted(m for m in GRAPH[module] if m.split(".")[1] in ABOVE_SIM)
    assert upward == [], f"{module} imports {upward}"


@pytest.mark.parametrize(
    "module",
    sorted(
        m for m in GRAPH if m.startswith("simgrasp.data") and not m.startswith("simgrasp.datagen")
    ),
)
def test_data_formats_need_no_mujoco(module):
    users = sorted(m for m in {module} | _reachable(module) if "mujoco" in EXTERNAL[m])
    assert users == [], f"{module} reaches MuJoCo through {users}"
