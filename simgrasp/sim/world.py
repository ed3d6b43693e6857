"""The runtime grasp world: a compiled table, Baxter-like left arm, cameras and one object
(or several, for a clutter scene), with the queries a trial needs (poses, contacts, settling).

With several objects, the object queries (pose, speed, contacts, friction) are about the
*focused* one (:meth:`World.focus`, the first by default): the one a grasp is judged on.

:mod:`simgrasp.sim.scene` composes and compiles it (:func:`~simgrasp.sim.scene.build_world`);
a :class:`World` can be reused across trials of the same object: call :meth:`World.reset` and
:meth:`World.spawn_object` again. It is given the arm's rest poses by its builder and imports
nothing of the control layer.

Frames and units: metres, radians, seconds. The world frame is Baxter's torso frame (x
forward, y to the robot's left, z up); the table top is the plane z = ``table_height_m``.
Quaternions are ``(w, x, y, z)``. Camera poses use MuJoCo's camera frame convention: the
camera looks along its -z axis, image right is +x and image up is +y.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from simgrasp.objects.asset import ObjectAsset
from simgrasp.objects.resting_poses import RestingPose
from simgrasp.sim.robot import (
    ARM_ACTUATORS,
    ARM_JOINTS,
    FINGER_JOINTS,
    GRIPPER_ACTUATOR,
    GRIPPER_MAX_OPENING_M,
    HEAD_CAMERA,
    OBJECT_BODY,
    PAD_GEOMS,
    ROBOT_ROOT_BODY,
    TABLE_GEOMS,
    TCP_SITE,
    ArmRestPoses,
)

#: The MuJoCo warnings that mean the simulation diverged (MuJoCo resets the state on them).
_DIVERGENCE_WARNINGS = np.array(
    [
        mujoco.mjtWarning.mjWARN_BADQACC,
        mujoco.mjtWarning.mjWARN_BADQPOS,
        mujoco.mjtWarning.mjWARN_BADQVEL,
    ],
    dtype=int,
)


@dataclass(frozen=True)
class WorldConfig:
    """The numbers that define the world around the arm.

    Attributes:
        timestep_s: physics timestep [s].
        workspace_center_m: ``(x, y)`` centre of the square workspace on the table [m].
        workspace_size_m: side of the square workspace [m]; spawned footprints stay inside.
        head_camera_xy_m: ``(x, y)`` of the head camera above the torso [m].
        head_camera_depression_deg: angle of the optical axis below the horizontal [deg];
            the camera's height follows from it (it looks at the workspace centre).
        head_camera_fovy_deg: vertical field of view [deg].
        image_size_px: width and height of the head camera's square image [px].
        side_camera_position_m: where the video camera stands; it looks at the workspace.
        ready_height_m: height of the TCP above the workspace centre in the ready pose [m].
        clear_tcp_position_m: where the TCP waits, pointing down, while the head camera
            takes its picture: beside the workspace, out of view, its shadow off the
            workspace [m].
        spawn_drop_m: height above the table an object is released from [m].
        settle_max_s: longest simulated time to wait for an object to come to rest [s].
        settle_speed_m_s: linear speed below which the object counts as at rest [m/s].
        settle_angular_speed_rad_s: angular speed below which it counts as at rest [rad/s].
    """

    timestep_s: float = 0.002
    workspace_center_m: tuple[float, float] = (0.60, 0.25)
    workspace_size_m: float = 0.30
    head_camera_xy_m: tuple[float, float] = (0.15, 0.0)
    head_camera_depression_deg: float = 60.0
    head_camera_fovy_deg: float = 20.0
    image_size_px: int = 320
    side_camera_position_m: tuple[float, float, float] = (1.45, -0.45, 0.55)
    ready_height_m: float = 0.30
    clear_tcp_position_m: tuple[float, float, float] = (0.35, 0.65, 0.25)
    spawn_drop_m: float = 0.003
    settle_max_s: float = 1.5
    settle_speed_m_s: float = 0.003
    settle_angular_speed_rad_s: float = 0.03

    def workspace_center_world_m(self, table_height_m: float = 0.0) -> np.ndarray:
        """``(3,)`` the workspace centre on the table top [m]."""
        x, y = self.workspace_center_m
        return np.array([x, y, table_height_m])

    def head_camera_position_m(self, table_height_m: float = 0.0) -> np.ndarray:
        """``(3,)`` the head camera's position: above ``head_camera_xy_m`` at the height
        from which the optical axis meets the workspace centre at the depression angle [m]."""
        target = self.workspace_center_world_m(table_height_m)
        xy = np.asarray(self.head_camera_xy_m, dtype=np.float64)
        distance_m = float(np.linalg.norm(target[:2] - xy))
        height_m = distance_m * np.tan(np.deg2rad(self.head_camera_depression_deg))
        return np.array([xy[0], xy[1], table_height_m + height_m])

    def T_world_head_camera(self, table_height_m: float = 0.0) -> np.ndarray:
        """``(4, 4)`` the head camera's pose (MuJoCo camera frame: looks along -z, +y up)."""
        eye = self.head_camera_position_m(table_height_m)
        return look_at(eye, self.workspace_center_world_m(table_height_m))


def look_at(eye_m: np.ndarray, target_m: np.ndarray) -> np.ndarray:
    """``(4, 4)`` pose of a MuJoCo camera at ``eye_m`` looking at ``target_m`` with no roll.

    The camera looks along its -z axis; its +x (image right) is horizontal and its +y
    (image up) points upward, so the image's horizontal is parallel to the table.
    """
    eye = np.asarray(eye_m, dtype=np.float64)
    forward = np.asarray(target_m, dtype=np.float64) - eye
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([right, up, -forward])
    T[:3, 3] = eye
    return T


@dataclass(frozen=True)
class WorldState:
    """A :meth:`World.snapshot`: MuJoCo's integration state, the warning counters and the
    focused object."""

    state: np.ndarray
    warnings: np.ndarray
    focused: int


def object_body_name(index: int) -> str:
    """The free body of a world's ``index``-th object: ``object``, ``object_1``, ..."""
    return OBJECT_BODY if index == 0 else f"{OBJECT_BODY}_{index}"


@dataclass(frozen=True)
class ObjectBody:
    """Where one object of a compiled world lives in the model.

    Attributes:
        asset: the object.
        body_id: its free body.
        qpos, dofs: its free joint's slices of ``qpos`` (position, quaternion) and ``qvel``.
        geom_ids: every geom of the body (visual and collision parts).
    """

    asset: ObjectAsset
    body_id: int
    qpos: slice
    dofs: slice
    geom_ids: frozenset[int]

    @classmethod
    def of(cls, model: mujoco.MjModel, asset: ObjectAsset, index: int) -> ObjectBody:
        body = model.body(object_body_name(index))
        joint = model.joint(f"{object_body_name(index)}_free")
        return cls(
            asset,
            body.id,
            slice(joint.qposadr[0], joint.qposadr[0] + 7),
            slice(joint.dofadr[0], joint.dofadr[0] + 6),
            frozenset(g for g in range(model.ngeom) if int(model.geom_bodyid[g]) == body.id),
        )


class World:
    """A compiled world and its state, with the queries a grasp trial needs.

    Attributes:
        model, data: the MuJoCo model and its state.
        config: the :class:`WorldConfig` it was built from.
        objects: every object's :class:`ObjectBody`, in the order built.
        rest_poses: the arm's ready and camera-clear configurations.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        config: WorldConfig,
        assets: Sequence[ObjectAsset],
        rest_poses: ArmRestPoses,
    ) -> None:
        self.model = model
        self.data = data
        self.config = config
        self.objects = tuple(ObjectBody.of(model, a, i) for i, a in enumerate(assets))
        self.focused = 0
        self.rest_poses = rest_poses
        self.arm_qpos_ids = np.array([model.joint(j).qposadr[0] for j in ARM_JOINTS])
        self.arm_dof_ids = np.array([model.joint(j).dofadr[0] for j in ARM_JOINTS])
        self.finger_qpos_ids = np.array([model.joint(j).qposadr[0] for j in FINGER_JOINTS])
        self.finger_dof_ids = np.array([model.joint(j).dofadr[0] for j in FINGER_JOINTS])
        self.arm_actuator_ids = np.array([model.actuator(a).id for a in ARM_ACTUATORS])
        self.gripper_actuator_id = model.actuator(GRIPPER_ACTUATOR).id
        self.tcp_site_id = model.site(TCP_SITE).id
        self.pad_geom_ids = tuple(model.geom(g).id for g in PAD_GEOMS)
        self.table_geom_ids = frozenset(model.geom(g).id for g in TABLE_GEOMS)
        root = model.body(ROBOT_ROOT_BODY).id
        robot_bodies = {b for b in range(model.nbody) if body_in_subtree(model, b, root)}
        self.robot_geom_ids = frozenset(
            g for g in range(model.ngeom) if int(model.geom_bodyid[g]) in robot_bodies
        )
        table_top = model.geom("table_top")
        self.table_height_m = float(table_top.pos[2] + table_top.size[2])
        # boolean masks over the geoms, for the contact queries of every control tick
        self._no_geoms = np.zeros(model.ngeom, dtype=bool)
        self._robot_mask = _geom_mask(model, self.robot_geom_ids)
        self._table_mask = _geom_mask(model, self.table_geom_ids)
        self._pad_masks = tuple(_geom_mask(model, [g]) for g in self.pad_geom_ids)
        self._object_masks = [_geom_mask(model, body.geom_ids) for body in self.objects]

    # --- which object ------------------------------------------------------------------

    def focus(self, index: int) -> None:
        """Make object ``index`` the one the object queries are about."""
        if not 0 <= index < len(self.objects):
            raise IndexError(f"object {index} of a world with {len(self.objects)}")
        self.focused = index

    @property
    def asset(self) -> ObjectAsset | None:
        """The focused object, or None in a world built without one."""
        return self.objects[self.focused].asset if self.objects else None

    @property
    def object_geom_ids(self) -> frozenset[int]:
        """Every geom of the focused object (none in a world without objects)."""
        return self.objects[self.focused].geom_ids if self.objects else frozenset()

    def _body(self) -> ObjectBody:
        if not self.objects:
            raise RuntimeError("this world was built without an object (build_world(None))")
        return self.objects[self.focused]

    # --- state -------------------------------------------------------------------------

    @property
    def time_s(self) -> float:
        return float(self.data.time)

    def reset(self) -> None:
        """Reset all state (time, velocities, warm starts) and put the arm in its
        camera-clear pose, out of the head camera's view."""
        mujoco.mj_resetData(self.model, self.data)
        self.reset_arm_to_clear()

    def reset_arm_to_ready(self) -> None:
        """Teleport the arm to the ready pose (TCP ``ready_height_m`` above the workspace
        centre, pointing down), gripper fully open, actuators holding it there."""
        self.set_arm_qpos(self.rest_poses.ready_qpos, GRIPPER_MAX_OPENING_M)

    def reset_arm_to_clear(self) -> None:
        """Teleport the arm to the camera-clear pose (TCP at ``clear_tcp_position_m``,
        pointing down), gripper fully open, actuators holding it there."""
        self.set_arm_qpos(self.rest_poses.clear_qpos, GRIPPER_MAX_OPENING_M)

    def set_arm_qpos(self, arm_qpos: np.ndarray, opening_m: float) -> None:
        """Teleport the arm to joint angles ``(7,)`` [rad] and the gripper to ``opening_m``,
        at rest, with the actuators commanded to hold this configuration."""
        opening_m = float(np.clip(opening_m, 0.0, GRIPPER_MAX_OPENING_M))
        self.data.qpos[self.arm_qpos_ids] = arm_qpos
        self.data.qpos[self.finger_qpos_ids] = opening_m / 2.0
        self.data.qvel[self.arm_dof_ids] = 0.0
        self.data.qvel[self.finger_dof_ids] = 0.0
        self.data.ctrl[self.arm_actuator_ids] = arm_qpos
        self.data.ctrl[self.gripper_actuator_id] = opening_m
        mujoco.mj_forward(self.model, self.data)

    def arm_qpos(self) -> np.ndarray:
        """``(7,)`` current arm joint angles [rad]."""
        return self.data.qpos[self.arm_qpos_ids].copy()

    def gripper_opening_m(self) -> float:
        """Current distance between the pad faces [m]."""
        return float(self.data.qpos[self.finger_qpos_ids].sum())

    def T_world_tcp(self) -> np.ndarray:
        """``(4, 4)`` current pose of the TCP site."""
        T = np.eye(4)
        T[:3, :3] = self.data.site_xmat[self.tcp_site_id].reshape(3, 3)
        T[:3, 3] = self.data.site_xpos[self.tcp_site_id]
        return T

    def T_world_camera_true(self, camera: str = HEAD_CAMERA) -> np.ndarray:
        """``(4, 4)`` the simulator's true pose of ``camera`` in the world.

        MuJoCo camera convention: the camera looks along its -z axis, image right is +x,
        image up is +y (not the optical/OpenCV frame; flip y and z for that).
        """
        camera_id = self.model.camera(camera).id
        T = np.eye(4)
        T[:3, :3] = self.data.cam_xmat[camera_id].reshape(3, 3)
        T[:3, 3] = self.data.cam_xpos[camera_id]
        return T

    def snapshot(self) -> WorldState:
        """The whole simulation state (integration state, warm starts, controls, warnings),
        for :meth:`restore`: stepping on from a restored snapshot repeats what followed it
        exactly (MuJoCo is deterministic). The derived quantities are brought up to date
        first (``mj_forward``), as :meth:`restore` does, so both start from the same data."""
        mujoco.mj_forward(self.model, self.data)
        kind = mujoco.mjtState.mjSTATE_INTEGRATION
        state = np.empty(mujoco.mj_stateSize(self.model, kind))
        mujoco.mj_getState(self.model, self.data, state, kind)
        warnings = np.array([w.number for w in self.data.warning])
        return WorldState(state, warnings, self.focused)

    def restore(self, snapshot: WorldState) -> None:
        """Put the simulation back in the state of ``snapshot`` (and its focus)."""
        mujoco.mj_setState(
            self.model, self.data, snapshot.state, mujoco.mjtState.mjSTATE_INTEGRATION
        )
        for warning, number in zip(self.data.warning, snapshot.warnings, strict=True):
            warning.number = int(number)
        self.focused = snapshot.focused
        mujoco.mj_forward(self.model, self.data)

    def step(self, n_steps: int = 1) -> None:
        """Advance the physics by ``n_steps`` timesteps with the current controls."""
        mujoco.mj_step(self.model, self.data, nstep=n_steps)

    def has_diverged(self) -> bool:
        """True if the state is not finite or MuJoCo raised a simulation warning."""
        if not (np.isfinite(self.data.qpos).all() and np.isfinite(self.data.qvel).all()):
            return True
        return bool(self.data.warning.number[_DIVERGENCE_WARNINGS].any())

    # --- the object --------------------------------------------------------------------

    def object_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The object frame's position ``(3,)`` [m] and orientation ``(4,)`` (w, x, y, z)."""
        qpos = self.data.qpos[self._body().qpos]
        return qpos[:3].copy(), qpos[3:].copy()

    def T_world_object(self) -> np.ndarray:
        """``(4, 4)`` pose of the object frame in the world."""
        return pose_matrix(*self.object_pose())

    def object_speed(self) -> tuple[float, float]:
        """The object's linear [m/s] and angular [rad/s] speed."""
        qvel = self.data.qvel[self._body().dofs]
        return float(np.linalg.norm(qvel[:3])), float(np.linalg.norm(qvel[3:]))

    def set_object_pose(self, position_m: np.ndarray, quat_wxyz: np.ndarray) -> None:
        """Teleport the object frame to a pose, at rest."""
        body = self._body()
        quat = np.asarray(quat_wxyz, dtype=np.float64)
        quat = quat / np.linalg.norm(quat)
        self.data.qpos[body.qpos] = np.concatenate([position_m, quat])
        self.data.qvel[body.dofs] = 0.0
        mujoco.mj_forward(self.model, self.data)

    def set_object_friction(self, friction: float) -> None:
        """Give every collision part of the focused object the sliding friction ``friction``
        (the object's contacts take it: the parts have the highest contact priority)."""
        set_object_friction(self.model, friction, self._body().body_id)

    def sample_object_pose(
        self, rng: np.random.Generator, resting: RestingPose | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """A random resting pose: random yaw, and a centre drawn so that the yawed
        footprint (the bounding box of the x-y extents) stays inside the workspace square;
        released ``spawn_drop_m`` above the table. The object rests in its natural pose, or
        in the stable pose ``resting`` (whose rest frame is then yawed and placed)."""
        size_m = self._body().asset.size_m if resting is None else resting.size_m
        yaw_rad = float(rng.uniform(-np.pi, np.pi))
        half_x, half_y = 0.5 * size_m[0], 0.5 * size_m[1]
        c, s = abs(np.cos(yaw_rad)), abs(np.sin(yaw_rad))
        extent_m = np.array([c * half_x + s * half_y, s * half_x + c * half_y])
        slack_m = np.maximum(0.5 * self.config.workspace_size_m - extent_m, 0.0)
        xy = np.asarray(self.config.workspace_center_m) + rng.uniform(-slack_m, slack_m)
        position = np.array([xy[0], xy[1], self.table_height_m + self.config.spawn_drop_m])
        quat = np.array([np.cos(yaw_rad / 2.0), 0.0, 0.0, np.sin(yaw_rad / 2.0)])
        if resting is None:
            return position, quat
        T_world_object = pose_matrix(position, quat) @ resting.T_rest_object
        object_quat = np.zeros(4)
        mujoco.mju_mat2Quat(object_quat, np.ascontiguousarray(T_world_object[:3, :3]).ravel())
        return T_world_object[:3, 3].copy(), object_quat

    def spawn_object(
        self, rng: np.random.Generator, resting: RestingPose | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Drop the object at :meth:`sample_object_pose` (in its natural pose, or in the
        stable pose ``resting``) and let it settle; returns the settled pose (position [m],
        quaternion w, x, y, z)."""
        self.set_object_pose(*self.sample_object_pose(rng, resting))
        self.settle()
        return self.object_pose()

    def settle(self, max_time_s: float | None = None) -> bool:
        """Step the physics until every object is at rest (or ``max_time_s`` passed, default
        ``config.settle_max_s``); True if they came to rest."""
        if not self.objects:
            return True
        max_time_s = self.config.settle_max_s if max_time_s is None else max_time_s
        dt = self.model.opt.timestep
        chunk = max(1, int(round(0.01 / dt)))  # check every 10 ms
        n_checks = max(1, int(np.ceil(max_time_s / (chunk * dt))))
        calm = 0
        for _ in range(n_checks):
            self.step(chunk)
            calm = calm + 1 if self._objects_at_rest() else 0
            if calm >= 3:
                return True
        return False

    def _objects_at_rest(self) -> bool:
        for body in self.objects:
            qvel = self.data.qvel[body.dofs]
            if (
                np.linalg.norm(qvel[:3]) >= self.config.settle_speed_m_s
                or np.linalg.norm(qvel[3:]) >= self.config.settle_angular_speed_rad_s
            ):
                return False
        return True

    # --- contacts ----------------------------------------------------------------------

    def _contacts_between(self, first: np.ndarray, second: np.ndarray) -> np.ndarray:
        """Which active contacts join a geom of mask ``first`` to one of mask ``second``
        (boolean masks over the model's geoms; either order), one flag per contact."""
        geom = self.data.contact.geom[: self.data.ncon]
        a, b = geom[:, 0], geom[:, 1]
        return (first[a] & second[b]) | (first[b] & second[a])

    def object_touches_pads(self) -> tuple[bool, bool]:
        """Whether the object touches the (left, right) finger pad."""
        on_object = self._object_masks[self.focused] if self.objects else self._no_geoms
        left, right = (self._contacts_between(pad, on_object).any() for pad in self._pad_masks)
        return bool(left), bool(right)

    def pad_object_contact_normals(self) -> np.ndarray:
        """``(N, 3)`` unit normals (world frame) of the contacts between a finger pad and the
        object."""
        on_object = self._object_masks[self.focused] if self.objects else self._no_geoms
        either_pad = self._pad_masks[0] | self._pad_masks[1]
        touching = self._contacts_between(either_pad, on_object)
        return self.data.contact.frame[: self.data.ncon][touching, :3].copy()

    def robot_touches_table(self) -> bool:
        """Whether any geom of the arm or gripper touches the table top or the floor."""
        return bool(self._contacts_between(self._robot_mask, self._table_mask).any())

    def object_touches_robot(self) -> bool:
        """Whether the object touches any geom of the arm or gripper."""
        on_object = self._object_masks[self.focused] if self.objects else self._no_geoms
        return bool(self._contacts_between(self._robot_mask, on_object).any())


def _geom_mask(model: mujoco.MjModel, geom_ids: Iterable[int]) -> np.ndarray:
    """``(ngeom,)`` True at ``geom_ids``."""
    mask = np.zeros(model.ngeom, dtype=bool)
    mask[list(geom_ids)] = True
    return mask


def object_collision_geoms(model: mujoco.MjModel, body_id: int | None = None) -> np.ndarray:
    """Ids of the collision parts of body ``body_id`` (default: the free body ``object``) in a
    compiled ``model``."""
    body = model.body(OBJECT_BODY).id if body_id is None else body_id
    return np.flatnonzero(
        (model.geom_bodyid == body) & ((model.geom_contype != 0) | (model.geom_conaffinity != 0))
    )


def set_object_friction(model: mujoco.MjModel, friction: float, body_id: int | None = None) -> None:
    """Give every collision part of body ``body_id`` (default: the free body ``object``) the
    sliding friction ``friction``; its contacts take it (the parts have the highest contact
    priority)."""
    model.geom_friction[object_collision_geoms(model, body_id), 0] = float(friction)


def pose_matrix(position_m: np.ndarray, quat_wxyz: np.ndarray) -> np.ndarray:
    """``(4, 4)`` homogeneous transform of a position ``(3,)`` [m] and a unit quaternion
    ``(w, x, y, z)``."""
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, np.asarray(quat_wxyz, dtype=np.float64))
    T = np.eye(4)
    T[:3, :3] = R.reshape(3, 3)
    T[:3, 3] = position_m
    return T


def body_in_subtree(model: mujoco.MjModel, body: int, root: int) -> bool:
    """Whether body id ``body`` is ``root`` or one of its descendants (every body is in the
    world body's subtree, id 0)."""
    while body > 0:
        if body == root:
            return True
        body = int(model.body_parentid[body])
    return root == 0
