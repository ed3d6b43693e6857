"""Composing the grasp world with ``mujoco.MjSpec``.

``scenes/table_workspace.xml`` is the root; the torso and left arm of
``scenes/baxter_left_arm.xml`` are attached to its world body at the origin; the head and
side cameras and the object (a free body named ``object``; a clutter scene's further objects
``object_1``, ``object_2``...) are added in code. Parsing and
attaching happen once per process; each :func:`build_world` copies that cached spec, adds the
object and compiles (a few milliseconds), so building one world per trial is cheap.
"""

from __future__ import annotations

import contextlib
import functools
import warnings
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import cast

import mujoco
import numpy as np
import trimesh

from simgrasp.objects.asset import ObjectAsset
from simgrasp.objects.materials import (
    CONTACT_SOLIMP,
    CONTACT_SOLREF,
    OBJECT_CONTACT_PRIORITY,
    ROLLING_FRICTION_M,
    TORSIONAL_FRICTION_M,
)
from simgrasp.sim.robot import (
    ARM_XML,
    COLLISION_GROUP,
    HEAD_CAMERA,
    ROBOT_ROOT_BODY,
    SIDE_CAMERA,
    TABLE_XML,
    VISUAL_GROUP,
    ArmRestPoses,
)
from simgrasp.sim.world import World, WorldConfig, look_at, object_body_name


def _quat_from_matrix(R: np.ndarray) -> np.ndarray:
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(R, dtype=np.float64).reshape(9))
    return quat


@functools.lru_cache(maxsize=1)
def _robot_on_table_spec() -> mujoco.MjSpec:
    """The table scene with the arm attached at the origin; parsed once, copied per world."""
    table = mujoco.MjSpec.from_file(str(TABLE_XML))
    with attachment_warnings_silenced():
        attach_arm_body(table.worldbody.add_frame(), ROBOT_ROOT_BODY)
        table.compile()  # resolve the attachment once, so copies compile quickly
    return table


@contextlib.contextmanager
def attachment_warnings_silenced() -> Iterator[None]:
    """Silence MuJoCo's warning that a spec attached with an empty prefix may not save back
    to XML: our composed specs are compiled, never saved."""
    previous_handler = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(lambda message: None)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            yield
    finally:
        mujoco.set_mju_user_warning(previous_handler)


def attach_arm_body(frame: mujoco.MjsFrame, body: str) -> None:
    """Attach ``body`` of ``scenes/baxter_left_arm.xml`` (and its subtree) to ``frame``,
    keeping its names (``tcp``, ``left_pad``...): an empty prefix. Call it inside
    :func:`attachment_warnings_silenced`."""
    arm = mujoco.MjSpec.from_file(str(ARM_XML))
    frame.attach_body(arm.body(body), "", "")


@functools.lru_cache(maxsize=256)
def _convex_volume_m3(path: Path) -> float:
    """Volume [m^3] of the convex hull of one collision part (MuJoCo collides hulls)."""
    # trimesh types load() as Geometry; force="mesh" makes it a Trimesh.
    mesh = cast(trimesh.Trimesh, trimesh.load(str(path), force="mesh", process=False))
    return float(mesh.convex_hull.volume)


def add_cameras(spec: mujoco.MjSpec, config: WorldConfig) -> None:
    T_world_head = config.T_world_head_camera()
    spec.worldbody.add_camera(
        name=HEAD_CAMERA,
        pos=T_world_head[:3, 3],
        quat=_quat_from_matrix(T_world_head[:3, :3]),
        fovy=config.head_camera_fovy_deg,
        resolution=[config.image_size_px, config.image_size_px],
    )
    target = config.workspace_center_world_m() + np.array([0.0, 0.0, 0.08])
    T_world_side = look_at(np.asarray(config.side_camera_position_m), target)
    spec.worldbody.add_camera(
        name=SIDE_CAMERA,
        pos=T_world_side[:3, 3],
        quat=_quat_from_matrix(T_world_side[:3, :3]),
        fovy=45.0,
    )


def add_object(spec: mujoco.MjSpec, obj: ObjectAsset, index: int = 0) -> None:
    """A free body (:func:`~simgrasp.sim.world.object_body_name` of ``index``) with one visual
    mesh and one collision geom per convex part.

    The asset's mass is split over the parts in proportion to their convex volumes. The parts
    have the highest contact priority, so every contact with the object uses the object's
    friction (its material's, :mod:`simgrasp.objects.materials`), not the larger of two.
    """
    name = object_body_name(index)
    body = spec.worldbody.add_body(name=name, pos=[0.0, 0.0, 0.5 + 0.3 * index])
    body.add_freejoint(name=f"{name}_free")
    spec.add_mesh(name=f"{name}_visual", file=str(obj.visual_mesh))
    body.add_geom(
        name=f"{name}_visual",
        type=mujoco.mjtGeom.mjGEOM_MESH,
        meshname=f"{name}_visual",
        contype=0,
        conaffinity=0,
        group=VISUAL_GROUP,
        mass=0.0,
        rgba=list(obj.rgba),
    )
    volumes_m3 = np.array([_convex_volume_m3(Path(p)) for p in obj.collision_meshes])
    masses_kg = obj.mass_kg * volumes_m3 / volumes_m3.sum()
    for i, (path, mass_kg) in enumerate(zip(obj.collision_meshes, masses_kg, strict=True)):
        part = f"{name}_part_{i}"
        spec.add_mesh(name=part, file=str(path))
        body.add_geom(
            name=part,
            type=mujoco.mjtGeom.mjGEOM_MESH,
            meshname=part,
            contype=1,
            conaffinity=1,
            group=COLLISION_GROUP,
            mass=float(mass_kg),
            condim=4,
            priority=OBJECT_CONTACT_PRIORITY,
            solref=list(CONTACT_SOLREF),
            solimp=list(CONTACT_SOLIMP),
            friction=[obj.nominal_friction, TORSIONAL_FRICTION_M, ROLLING_FRICTION_M],
            rgba=[0.5, 0.5, 0.5, 0.0],
        )


def scene_table_height_m() -> float:
    """The height of the table top in the scene file [m] (world frame)."""
    table_top = _robot_on_table_spec().geom("table_top")
    return float(table_top.pos[2] + table_top.size[2])


def build_world(
    obj: ObjectAsset | Sequence[ObjectAsset] | None,
    rest_poses: ArmRestPoses,
    config: WorldConfig = WorldConfig(),
    before_compile: Callable[[mujoco.MjSpec], None] | None = None,
) -> World:
    """Compile the table, the arm (in its camera-clear pose) and, if given, the object (or
    the objects of a clutter scene, in order).

        ``rest_poses`` are the arm's ready and clear configurations for ``config`` (solved by
        the IK layer: :func:`simgrasp.control.build_arm_world` builds a world with them). The
        object starts out of the way (0.5 m above the origin); place it with
        :meth:`World.spawn_object` or :meth:`World.set_object_pose`. ``before_compile`` may add
        to the spec last (the dataset's texture materials).
    """
    spec = _robot_on_table_spec().copy()
    spec.option.timestep = config.timestep_s
    add_cameras(spec, config)
    assets = [] if obj is None else [obj] if isinstance(obj, ObjectAsset) else list(obj)
    for index, asset in enumerate(assets):
        add_object(spec, asset, index)
    if before_compile is not None:
        before_compile(spec)
    model = spec.compile()
    world = World(model, mujoco.MjData(model), config, assets, rest_poses)
    world.reset()
    return world
