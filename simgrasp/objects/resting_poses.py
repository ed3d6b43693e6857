"""The ways an object can rest on a table: its stable poses, beyond the natural one.

:func:`resting_poses` asks trimesh (``trimesh.poses.compute_stable_poses``: the convex hull
faces the centre of mass projects into, each with the probability of landing on it from a
random drop) for the stable poses of an object's render mesh, and puts each in this
project's object-frame convention: in the *rest frame* of a pose the object lies on the
plane z = 0 with its footprint's bounding box centred on the origin. The natural pose (the
object frame itself, up to a turn about z) is among them and flagged.

Frames: ``T_rest_object`` maps object-frame points into the rest frame; metres.
"""

from __future__ import annotations

import functools
import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import cast

import numpy as np
import trimesh

#: A pose whose rest-frame z axis is within this angle of the object frame's is natural.
NATURAL_TILT_DEG = 5.0
#: Poses less likely than this (from a random drop) are left out: thin slivers of the hull.
MIN_PROBABILITY = 0.02


@dataclass(frozen=True)
class RestingPose:
    """One stable pose of an object.

    Attributes:
        T_rest_object: ``(4, 4)`` object frame -> rest frame.
        probability: trimesh's estimate of landing in it from a random drop.
        size_m: ``(3,)`` the mesh's bounding box extents in the rest frame [m].
        natural: the object frame's own pose (its z axis up).
    """

    T_rest_object: np.ndarray
    probability: float
    size_m: tuple[float, float, float]
    natural: bool

    def key(self) -> str:
        """A short digest naming the pose (for cache file names)."""
        return hashlib.sha256(np.round(self.T_rest_object, 9).tobytes()).hexdigest()[:16]


@functools.lru_cache(maxsize=64)
def resting_poses(mesh_path: Path) -> tuple[RestingPose, ...]:
    """The stable poses of the mesh at ``mesh_path`` (object frame), most likely first."""
    return mesh_resting_poses(cast(trimesh.Trimesh, trimesh.load(str(mesh_path), force="mesh")))


def mesh_resting_poses(mesh: trimesh.Trimesh) -> tuple[RestingPose, ...]:
    """The stable poses of ``mesh`` (its own frame taken as the object frame), most likely
    first."""
    transforms, probabilities = trimesh.poses.compute_stable_poses(mesh)
    poses = []
    for T, probability in zip(transforms, probabilities, strict=True):
        if probability < MIN_PROBABILITY:
            continue
        vertices = mesh.vertices @ T[:3, :3].T + T[:3, 3]
        low, high = vertices.min(axis=0), vertices.max(axis=0)
        T = T.copy()
        T[:3, 3] -= [0.5 * (low[0] + high[0]), 0.5 * (low[1] + high[1]), low[2]]
        natural = T[2, 2] > np.cos(np.deg2rad(NATURAL_TILT_DEG))
        size = high - low
        poses.append(
            RestingPose(
                T,
                float(probability),
                (float(size[0]), float(size[1]), float(size[2])),
                bool(natural),
            )
        )
    return tuple(sorted(poses, key=lambda p: -p.probability))


def other_resting_pose(mesh_path: Path, quantile: float) -> RestingPose | None:
    """A stable pose other than the natural one, drawn by ``quantile`` in ``[0, 1)`` with the
    poses' probabilities; None when the object has no other."""
    return _drawn([p for p in resting_poses(mesh_path) if not p.natural], quantile)


def any_resting_pose(mesh_path: Path, quantile: float) -> RestingPose | None:
    """A stable pose drawn by ``quantile`` in ``[0, 1)`` with the poses' probabilities; None
    for the natural pose (or an object trimesh finds no stable pose of)."""
    pose = _drawn(list(resting_poses(mesh_path)), quantile)
    return None if pose is None or pose.natural else pose


def closest_resting_pose(mesh_path: Path, R_world_object: np.ndarray) -> RestingPose | None:
    """The stable pose whose up direction is nearest the object's now (its orientation
    ``R_world_object`` (3, 3)); None when that is the natural pose."""
    up_object = np.asarray(R_world_object)[2, :3]  # the world's z axis in the object frame
    poses = resting_poses(mesh_path)
    natural_up = np.array([0.0, 0.0, 1.0])
    ups = [natural_up] + [p.T_rest_object[2, :3] for p in poses]
    best = int(np.argmax([float(up @ up_object) for up in ups]))
    pose = None if best == 0 else poses[best - 1]
    return None if pose is None or pose.natural else pose


def _drawn(poses: list[RestingPose], quantile: float) -> RestingPose | None:
    if not poses:
        return None
    weights = np.array([p.probability for p in poses])
    cumulative = np.cumsum(weights / weights.sum())
    index = int(np.searchsorted(cumulative, quantile, side="right"))
    return poses[min(index, len(poses) - 1)]


def posed_mesh_file(mesh_path: Path, pose: RestingPose, folder: Path) -> Path:
    """The mesh at ``mesh_path`` moved into ``pose``'s rest frame, written (once) to
    ``folder`` under a name made of the mesh's bytes and the pose."""
    digest = hashlib.sha256(Path(mesh_path).read_bytes()).hexdigest()[:16]
    path = Path(folder) / f"{digest}_{pose.key()}.obj"
    if not path.is_file():
        mesh = cast(trimesh.Trimesh, trimesh.load(str(mesh_path), force="mesh"))
        mesh.apply_transform(pose.T_rest_object)
        path.parent.mkdir(parents=True, exist_ok=True)
        temporary = path.with_suffix(".tmp.obj")
        mesh.export(temporary)
        temporary.replace(path)
    return path
