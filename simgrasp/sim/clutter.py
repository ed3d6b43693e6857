"""Clutter scenes: several objects placed together on the table, as in VGN's ``pile`` and
``packed`` scenarios (Breyer et al. 2020).

- ``pile``: the objects are dropped one after another, each in one of its stable poses
  (drawn with the poses' drop probabilities, :mod:`simgrasp.objects.resting_poses`)
  and a random yaw, from just above the pile's current top at a random point within
  ``pile_radius_m`` of the workspace centre, and left to settle: they tip over, lean on and
  lie across each other.
- ``packed``: each object stands in its natural resting pose with a random yaw at a random
  point of the workspace (its footprint inside it), rejected while it overlaps an object
  already placed (``placement_tries`` poses per object); then all settle.

An object that ends outside the workspace square (grown by ``workspace_margin_m``) or below
the table top has left the scene: it is *parked* on the floor behind the robot, out of the
head camera's view and the arm's way, where a grasped object is put too.

Frames and units: the world frame of :mod:`simgrasp.sim.world`; metres, radians.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from simgrasp.objects.resting_poses import any_resting_pose
from simgrasp.sim.world import World, object_collision_geoms, pose_matrix

#: The scene kinds.
ARRANGEMENTS = ("pile", "packed")

#: Where parked objects stand on the floor: ``x`` behind the robot, one ``y`` slot each [m].
PARK_X_M = -1.5
PARK_Y_SPACING_M = 0.4
FLOOR_Z_M = -0.9


@dataclass(frozen=True)
class ClutterConfig:
    """How a clutter scene is made and when it ends.

    Attributes:
        arrangement: ``pile`` or ``packed`` (see the module docstring).
        min_objects, max_objects: each scene draws this many objects (inclusive); a scene in
            which fewer than ``min_objects`` end in the workspace is skipped.
        max_consecutive_failures: the scene ends after this many failed attempts in a row
            (or when the table is clear).
        pile_radius_m: a pile's drop points lie within this radius of the workspace centre.
        pile_drop_gap_m: each object is released this far above the pile's top.
        placement_tries: poses tried per object of a packed scene before it is left out.
        workspace_margin_m: how far outside the workspace square an object still counts as in
            the scene [m].
    """

    arrangement: str = "pile"
    min_objects: int = 3
    max_objects: int = 6
    max_consecutive_failures: int = 2
    pile_radius_m: float = 0.06
    pile_drop_gap_m: float = 0.01
    placement_tries: int = 20
    workspace_margin_m: float = 0.03

    def __post_init__(self) -> None:
        if self.arrangement not in ARRANGEMENTS:
            raise ValueError(f"arrangement {self.arrangement!r}; valid: {', '.join(ARRANGEMENTS)}")
        if not 1 <= self.min_objects <= self.max_objects:
            raise ValueError("need 1 <= min_objects <= max_objects")


def park_object(world: World, index: int) -> None:
    """Stand object ``index`` upright on the floor in its own slot behind the robot, at rest
    (out of the scene)."""
    world.focus(index)
    y_m = PARK_Y_SPACING_M * (index - 0.5 * (len(world.objects) - 1))
    world.set_object_pose(np.array([PARK_X_M, y_m, FLOOR_Z_M + 0.001]), np.array([1.0, 0, 0, 0]))


def in_scene(world: World, index: int, margin_m: float) -> bool:
    """Whether object ``index`` rests on the table inside the workspace square grown by
    ``margin_m`` (judged at its frame's origin)."""
    position = world.data.qpos[world.objects[index].qpos][:3]
    half = 0.5 * world.config.workspace_size_m + margin_m
    offset = np.abs(position[:2] - np.asarray(world.config.workspace_center_m))
    return bool(np.all(offset <= half) and position[2] > world.table_height_m - 0.01)


def place_objects(world: World, config: ClutterConfig, rng: np.random.Generator) -> list[int]:
    """Arrange every object of ``world`` as ``config.arrangement`` says and let them settle;
    return the indices of those in the scene (the others are parked)."""
    for index in range(len(world.objects)):
        park_object(world, index)
    if config.arrangement == "pile":
        placed = _drop_pile(world, config, rng)
    else:
        placed = _place_packed(world, config, rng)
    world.settle()
    return remove_departed(world, placed, config.workspace_margin_m)


def remove_departed(world: World, indices: list[int], margin_m: float) -> list[int]:
    """Park the objects of ``indices`` that are no longer in the scene; return the others."""
    staying = [i for i in indices if in_scene(world, i, margin_m)]
    for index in set(indices) - set(staying):
        park_object(world, index)
    return staying


def _top_m(world: World, indices: list[int]) -> float:
    """The height of the highest bounding sphere top of the objects ``indices`` [m]."""
    top = world.table_height_m
    for index in indices:
        geoms = object_collision_geoms(world.model, world.objects[index].body_id)
        top = max(
            top, float(np.max(world.data.geom_xpos[geoms, 2] + world.model.geom_rbound[geoms]))
        )
    return top


def _drop_pile(world: World, config: ClutterConfig, rng: np.random.Generator) -> list[int]:
    placed: list[int] = []
    centre = np.asarray(world.config.workspace_center_m)
    for index in range(len(world.objects)):
        asset = world.objects[index].asset
        pose = any_resting_pose(asset.visual_mesh, float(rng.uniform()))
        yaw = rng.uniform(-np.pi, np.pi)
        radius_m = config.pile_radius_m * np.sqrt(rng.uniform())
        angle = rng.uniform(-np.pi, np.pi)
        xy = centre + radius_m * np.array([np.cos(angle), np.sin(angle)])
        drop_m = _top_m(world, placed) - world.table_height_m + config.pile_drop_gap_m
        T_world_rest = pose_matrix(
            np.array([xy[0], xy[1], world.table_height_m + drop_m]),
            np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)]),
        )
        T_world_object = T_world_rest @ (np.eye(4) if pose is None else pose.T_rest_object)
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, np.ascontiguousarray(T_world_object[:3, :3]).ravel())
        world.focus(index)
        world.set_object_pose(T_world_object[:3, 3], quat)
        world.settle()
        placed.append(index)
    return placed


def _overlaps(world: World, index: int, others: list[int]) -> bool:
    mujoco.mj_forward(world.model, world.data)
    mine = set(world.objects[index].geom_ids)
    theirs = set().union(*(world.objects[i].geom_ids for i in others))
    for a, b in world.data.contact.geom[: world.data.ncon]:
        if (a in mine and b in theirs) or (b in mine and a in theirs):
            return True
    return False


def _place_packed(world: World, config: ClutterConfig, rng: np.random.Generator) -> list[int]:
    placed: list[int] = []
    for index in range(len(world.objects)):
        world.focus(index)
        for _ in range(config.placement_tries):
            world.set_object_pose(*world.sample_object_pose(rng))
            if not _overlaps(world, index, placed):
                placed.append(index)
                break
        else:
            park_object(world, index)
    return placed
