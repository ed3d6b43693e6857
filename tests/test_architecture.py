"""The import graph of ``simgrasp/``, read from the source: its rooms stand in one floor order,
no module or room is on an import cycle, and the pure rooms need no MuJoCo.

Every ``import`` counts, a function's lazy import as much as a module's: a lazy import hides
a dependency, it does not remove it.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE_DIR = Path(__file__).resolve().parents[1] / "simgrasp"

#: Every room, ground floor first: a room imports only rooms below it. A room is a top-level
#: module or folder of ``simgrasp/`` (``detectors/`` counts each family as one room).
FLOORS = (
    "simgrasp",  # the package's face: __version__ and lazy public names, no import
    "errors",
    "provenance",
    "resources",
    "phase_timer",
    "registry",
    "output_paths",
    "camera_model",  # pinhole geometry, no renderer
    "grasp",  # rectangles and grasp poses: pure geometry on the camera model
    "data",  # Cornell-format datasets
    "groundtruth",  # grasps from meshes (privileged)
    "objects",  # the object library, users' meshes, every generator
    "sim",  # the MuJoCo world: scene, robot, renderer, depth sensor, calibration
    "detectors",  # the families' package: a docstring
    "detectors.common",  # the skeleton every learned family shares
    "detectors.oriented_anchor",  # the paper's detector
    "detectors.ggcnn",
    "experiments",  # the paper-table experiments on the detector
    "control",  # grasps become arm motions
    "policies",  # the plug-in API and the built-in policies
    "analysis",  # reading, tallying and testing rows
    "bench",  # trials, runs, comparisons and regression gates
    "datagen",  # the simulated dataset
    "cli",  # parses and prints
)

#: Rooms whose code and everything it imports must run without MuJoCo.
MUJOCO_FREE = ("camera_model", "grasp", "data", "groundtruth", "detectors")


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE_DIR.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def room(module: str) -> str:
    """The room of a module: ``simgrasp.sim.world`` -> ``sim``."""
    parts = module.split(".")[1:]
    if not parts:
        return "simgrasp"
    if parts[0] == "detectors" and len(parts) > 1:
        return f"detectors.{parts[1]}"
    return parts[0]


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
ROOM_GRAPH: dict[str, set[str]] = {}
for _module, _targets in GRAPH.items():
    ROOM_GRAPH.setdefault(room(_module), set()).update(
        room(t) for t in _targets if room(t) != room(_module)
    )


def _reachable(start: str, graph: dict[str, set[str]]) -> set[str]:
    seen, todo = set(), [start]
    while todo:
        for nxt in graph.get(todo.pop(), ()):
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return seen


def test_the_graph_was_read():
    assert len(GRAPH) > 80
    assert "simgrasp.sim.robot" in GRAPH["simgrasp.control.ik"]
    assert "sim" in ROOM_GRAPH["control"] and "grasp" in ROOM_GRAPH["groundtruth"]


def test_every_room_has_its_floor():
    assert sorted(ROOM_GRAPH) == sorted(FLOORS), "a room is missing from FLOORS, or is gone"


@pytest.mark.parametrize("name", FLOORS)
def test_a_room_imports_only_rooms_below_it(name):
    below = set(FLOORS[: FLOORS.index(name)])
    upward = sorted(ROOM_GRAPH[name] - below)
    assert upward == [], f"{name} imports {upward}, which stand on or above it"


def test_no_folder_is_on_an_import_cycle():
    folders: dict[str, set[str]] = {}
    for name, targets in ROOM_GRAPH.items():
        folder = name.split(".")[0]
        folders.setdefault(folder, set()).update(
            t.split(".")[0] for t in targets if t.split(".")[0] != folder
        )
    cycles = sorted(f for f in folders if f in _reachable(f, folders) and f != "simgrasp")
    assert cycles == [], f"folders on an import cycle: {cycles}"


def test_no_module_imports_itself_through_others():
    cycles = sorted(m for m in GRAPH if m in _reachable(m, GRAPH) and not m.endswith("simgrasp"))
    # Packages (their __init__) re-export their modules; a cycle through one of them is
    # still a cycle of the modules, so only module files are reported.
    assert cycles == [], f"modules on an import cycle: {cycles}"


@pytest.mark.parametrize("module", sorted(m for m in GRAPH if room(m).split(".")[0] in MUJOCO_FREE))
def test_pure_rooms_need_no_mujoco(module):
    users = sorted(m for m in {module} | _reachable(module, GRAPH) if "mujoco" in EXTERNAL[m])
    assert users == [], f"{module} reaches MuJoCo through {users}"


def test_the_plug_in_api_imports_with_mujoco_blocked():
    """What an outside policy author imports loads where MuJoCo cannot be imported at all."""
    code = (
        "import sys; sys.modules['mujoco'] = None\n"
        "import simgrasp\n"
        "from simgrasp.policies.base import View, PrivilegedView, NamedPolicy\n"
        "import simgrasp.grasp, simgrasp.grasp.lifting, simgrasp.camera_model\n"
        "for name in ('Policy', 'View', 'Detections', 'GraspRectangle', 'GraspPoses',\n"
        "             'GraspPose', 'CameraIntrinsics', 'Failure'):\n"
        "    getattr(simgrasp, name)\n"
        "assert 'mujoco' not in [m for m in sys.modules if sys.modules[m] is not None]\n"
        "print('ok')\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stderr
