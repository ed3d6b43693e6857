"""One user mesh file checked, repaired and put in the object frame, or refused with a reason.

:func:`check_mesh_file` applies the rules of :mod:`simgrasp.objects.user_meshes` (units,
repair, volume, size, stable pose, gripper width) to one file. It is a module-level
function with picklable arguments and result because it runs in a child process under the
mesh's time and memory limit: ``trimesh.poses.compute_stable_poses`` alone ran 500 s and
took 5 GB on a 1.3M-triangle scan. Its warnings are phrases without the file's name (the
preparation cache serves them to any folder holding the same bytes).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import cast

import numpy as np
import trimesh

from simgrasp.objects.repair import RepairLimits, repair_mesh
from simgrasp.objects.resting_poses import mesh_resting_poses
from simgrasp.objects.shapes import Solid, to_object_frame

#: A bounding-box diagonal above this means the file is in millimetres [m].
MILLIMETRE_DIAGONAL_M = 2.0
#: Less enclosed volume than this is a sheet or a degenerate mesh, not a solid [m^3] (1 mm^3).
MIN_VOLUME_M3 = 1e-9
#: A mesh thinner than this along a bounding-box axis is a sheet, not a solid [m].
MIN_THICKNESS_M = 5e-4
#: A mesh whose largest side is shorter than this cannot be grasped by the 2 cm pads [m].
MIN_SIZE_M = 0.015
#: More triangles than this are not prepared (stable poses and decomposition would take
#: minutes and gigabytes); the user is asked to simplify the mesh.
MAX_FACES = 300_000
#: A mesh whose hull is at most this much larger (by volume) is convex: its hull is its part.
CONVEX_VOLUME_SLACK = 0.03


@dataclass(frozen=True)
class CheckSettings:
    """How a user's mesh is checked.

    Attributes:
        max_opening_m: the gripper's opening; a mesh whose narrower horizontal side is wider
            is refused [m].
        max_faces: a mesh with more triangles is refused.
        repair: how large a repair may be.
    """

    max_opening_m: float = 0.10
    max_faces: int = MAX_FACES
    repair: RepairLimits = RepairLimits()


@dataclass(frozen=True)
class CheckedMesh:
    """One mesh file after the checks.

    Attributes:
        vertices: ``(V, 3)`` in the object frame [m] (empty when refused).
        faces: ``(F, 3)`` vertex indices (empty when refused).
        notes: warnings about what was changed (units, repairs, pose), as phrases.
        refusal: why the mesh is not used, as a phrase (None when it is).
        convex: the mesh is convex (within :data:`CONVEX_VOLUME_SLACK`): its hull is its
            collision geometry.
    """

    vertices: np.ndarray
    faces: np.ndarray
    notes: tuple[str, ...]
    refusal: str | None = None
    convex: bool = False

    @property
    def mesh(self) -> trimesh.Trimesh:
        """The checked mesh (object frame)."""
        return trimesh.Trimesh(self.vertices, self.faces, process=False)


def refused(reason: str, notes: list[str] | tuple[str, ...] = ()) -> CheckedMesh:
    """A :class:`CheckedMesh` that is refused for ``reason``."""
    return CheckedMesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64), tuple(notes), reason)


def check_mesh_file(file: Path, settings: CheckSettings) -> CheckedMesh:
    """The mesh of ``file`` checked, repaired and in the object frame, or refused."""
    try:
        # trimesh types load() as Geometry; force="mesh" makes it a Trimesh.
        raw = cast(trimesh.Trimesh, trimesh.load(file, force="mesh", process=False))
    except Exception as error:  # any loader failure (format, parse, IO) means "unreadable"
        # trimesh reports undecodable bytes as a missing text-encoding module: say what it is.
        detail = "damaged, or not OBJ/STL" if isinstance(error, ImportError) else str(error)
        return refused(f"cannot read it as a mesh ({detail})")
    if len(raw.vertices) == 0:  # parsed, but nothing in it (with an encoding module
        # installed, trimesh parses undecodable bytes as an empty text file)
        return refused("cannot read it as a mesh (no vertices: damaged, or not OBJ/STL)")
    if not np.all(np.isfinite(np.asarray(raw.vertices))):
        return refused("it has NaN or infinite vertex coordinates")
    if len(raw.faces) == 0:
        return refused("it has no triangles")
    if len(raw.faces) > settings.max_faces:
        return refused(
            f"it has {len(raw.faces)} triangles, more than the {settings.max_faces} a mesh "
            "may have here; simplify it (e.g. MeshLab's quadric edge collapse decimation)"
        )
    repair = repair_mesh(raw, settings.repair)
    notes = [f"repaired: {'; '.join(repair.actions)}"] if _worth_saying(repair.actions) else []
    if repair.mesh is None:
        return refused(repair.refusal or "it cannot be repaired", notes)
    return _sized_and_posed(repair.mesh, notes, settings.max_opening_m)


def _worth_saying(actions: tuple[str, ...]) -> bool:
    """Merging an OBJ's per-face vertices alone is routine, not a warning."""
    return any(not a.startswith("merged ") for a in actions)


def _sized_and_posed(mesh: trimesh.Trimesh, notes: list[str], max_opening_m: float) -> CheckedMesh:
    """Units, volume, size, stable pose and gripper width (rules 1 and 3-4)."""
    if np.linalg.norm(mesh.extents) > MILLIMETRE_DIAGONAL_M:
        mesh.apply_scale(0.001)
        notes.append(
            f"bounding box diagonal over {MILLIMETRE_DIAGONAL_M:g} m, "
            "assuming millimetres and scaling by 1/1000"
        )
    if mesh.volume < MIN_VOLUME_M3 or float(min(mesh.extents)) < MIN_THICKNESS_M:
        return refused(
            f"it encloses no volume to simulate ({mesh.volume * 1e9:.2g} mm^3, "
            f"{min(mesh.extents) * 1000:.2g} mm thin: a sheet or a degenerate mesh); a solid "
            f"needs at least {MIN_THICKNESS_M * 1000:g} mm of thickness",
            notes,
        )
    if float(max(mesh.extents)) < MIN_SIZE_M:
        return refused(
            f"too small to grasp: its largest side is {max(mesh.extents) * 1000:.1f} mm, the "
            f"least is {MIN_SIZE_M * 1000:.0f} mm (is it in metres?)",
            notes,
        )
    poses = mesh_resting_poses(mesh)
    if poses and not any(p.natural for p in poses):
        mesh.apply_transform(poses[0].T_rest_object)
        notes.append(
            "it does not rest stably z up as given; turned onto its most likely "
            f"stable pose ({100 * poses[0].probability:.0f}% of random drops)"
        )
    mesh = to_object_frame(Solid(visual=mesh, convex_parts=())).visual
    width_m = float(min(mesh.extents[:2]))
    if width_m > max_opening_m:
        return refused(
            f"too big for the gripper: its narrower horizontal side is {width_m * 100:.1f} cm, "
            f"the gripper opens {max_opening_m * 100:.1f} cm (scaled by "
            f"{np.floor(100 * max_opening_m / width_m) / 100:.2f} or less it would fit)",
            notes,
        )
    convex = mesh.convex_hull.volume <= mesh.volume * (1.0 + CONVEX_VOLUME_SLACK)
    return CheckedMesh(
        np.asarray(mesh.vertices), np.asarray(mesh.faces), tuple(notes), None, convex
    )
