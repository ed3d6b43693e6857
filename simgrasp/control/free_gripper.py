"""A free-floating copy of the robot's gripper, for labelling grasps by simulated trials.

The scene (``mujoco.MjSpec``): ``scenes/table_workspace.xml``, the object, or a clutter
scene's several (as :func:`simgrasp.sim.scene.build_world` adds them), and the
``left_hand`` subtree of ``scenes/baxter_left_arm.xml`` (palm, fingers, pads, the
``gripper`` actuator, the opening tendon and the finger coupling) on a free joint, welded to
a mocap body that is moved along the grasp's path. No arm: a trial costs a few hundred
physics steps of a small model.

A trial (:func:`try_grasp`): the hand appears ``standoff_m`` behind the grasp pose, open to
the grasp's opening; it moves along the approach to the grasp pose (the TCP goes
``grasp_depth_m`` beyond the grasp point, less if the fingertips would come within
``fingertip_clearance_m`` of the table, as in :func:`simgrasp.control.execution.execute_grasp`),
closes by ramping the commanded opening down and squeezing, lifts and holds as a benchmark
trial does (the execution's ``lift_m``, ``lift_speed_m_s`` and ``hold_s``). Judged with the
benchmark's own :func:`~simgrasp.control.execution.grasp_succeeded` and threshold: the object
must end ``success_lift_m`` above its rest height touching both pads. (Lifting 10 cm and
asking for 8, as this gripper once did, failed heavy grasps that slide a few centimetres in
the pads and then hold: every rim grasp of the benchmark's bowl that holds on the arm.)
Before the fingers close, touching the table or pushing the object more than
``push_tolerance_m`` fails the trial, and closing that drags it more than
``drag_tolerance_m`` across the table, as in a benchmark trial.

In a scene of several objects (:meth:`FreeGripperWorld.try_grasp_in_scene`) the grasp is
judged on its target, its neighbours resting where they are: a grasp that collides with a
neighbour fails as it would on the arm, and one that holds the target but lifts a neighbour
a given height (``neighbour_lift_m``) or more off its rest height fails too
(``lifted_neighbour``), since it did not pick the object it aimed at alone.

Frames and units: the world frame of :mod:`simgrasp.sim.world`; metres, seconds.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import mujoco
import numpy as np

from simgrasp.control.execution import (
    ExecutionConfig,
    grasp_succeeded,
    horizontal_drag_m,
    usable_grasp_depth_m,
)
from simgrasp.grasp.outcome import Failure
from simgrasp.grasp.pose import GraspPose
from simgrasp.objects.asset import ObjectAsset
from simgrasp.sim.robot import (
    GRIPPER_ACTUATOR,
    GRIPPER_MAX_OPENING_M,
    PAD_GEOMS,
    TABLE_GEOMS,
    TABLE_XML,
    TCP_SITE,
)
from simgrasp.sim.scene import add_object, attach_arm_body, attachment_warnings_silenced
from simgrasp.sim.world import ObjectBody, WorldConfig, body_in_subtree, pose_matrix

#: The gripper's root body in ``baxter_left_arm.xml``.
HAND_BODY = "left_hand"
MOCAP_BODY = "hand_target"
FINGER_JOINTS = ("left_finger_slide", "right_finger_slide")


@dataclass(frozen=True)
class FreeGraspConfig:
    """How the free gripper tries a grasp.

    Attributes:
        standoff_m: start this far behind the grasp pose, along -approach [m].
        approach_speed_m_s: TCP speed along the approach [m/s].
        close_speed_m_s: rate at which the commanded opening shrinks to zero [m/s]; then
            the command jumps to ``execution.squeeze_target_m`` (full force).
        squeeze_s: time the fingers squeeze before the lift [s].
        control_every_n_steps: physics steps between target updates and checks.
        weld_solref: MuJoCo ``solref`` (time constant [s], damping ratio) of the weld that
            pulls the hand to its target.
        execution: the benchmark execution's grasp depth, fingertip clearance, minimum
            opening, push and drag tolerances, squeeze target, lift, hold and success
            threshold, shared with it.
    """

    standoff_m: float = 0.05
    approach_speed_m_s: float = 0.25
    close_speed_m_s: float = 0.3
    squeeze_s: float = 0.1
    control_every_n_steps: int = 5
    weld_solref: tuple[float, float] = (0.01, 1.0)
    execution: ExecutionConfig = field(default_factory=ExecutionConfig)


@dataclass(frozen=True)
class FreeGraspResult:
    """The outcome of one free-gripper trial: ``success``, the ``failure`` reason (None on
    success), the target object's final height above its rest height ``lift_m`` [m] and the
    simulated time ``sim_time_s`` [s]."""

    success: bool
    failure: Failure | None
    lift_m: float
    sim_time_s: float


#: An object's pose: position ``(3,)`` [m] and quaternion ``(4,)`` (w, x, y, z), world frame.
ObjectPose = tuple[np.ndarray, np.ndarray]


@functools.lru_cache(maxsize=4)
def _gripper_on_table_spec(weld_solref: tuple[float, float]) -> mujoco.MjSpec:
    """The table with the hand welded to a mocap body; parsed once, copied per object."""
    spec = mujoco.MjSpec.from_file(str(TABLE_XML))
    spec.worldbody.add_body(name=MOCAP_BODY, mocap=True)
    with attachment_warnings_silenced():
        attach_arm_body(spec.worldbody.add_frame(), HAND_BODY)
        hand = spec.body(HAND_BODY)
        hand.pos = [0.0, 0.0, 0.0]
        hand.add_freejoint(name=f"{HAND_BODY}_free")
        weld = spec.add_equality(
            type=mujoco.mjtEq.mjEQ_WELD,
            name1=MOCAP_BODY,
            name2=HAND_BODY,
            objtype=mujoco.mjtObj.mjOBJ_BODY,
            solref=list(weld_solref),
        )
        # anchor (3) at the hand's origin, relative pose (3 + 4) identity, torque scale:
        # the spec's default data puts the anchor 1 m off the hand, which turns small
        # rotation errors into centimetres of sag.
        weld.data[:11] = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
        spec.compile()  # resolve the attachment once, so copies compile quickly
    return spec


def _compile(
    assets: Sequence[ObjectAsset], config: WorldConfig, weld_solref: tuple[float, float]
) -> mujoco.MjModel:
    spec = _gripper_on_table_spec(tuple(weld_solref)).copy()
    spec.option.timestep = config.timestep_s
    for index, asset in enumerate(assets):
        add_object(spec, asset, index)
    return spec.compile()


class FreeGripperWorld:
    """The table, one object (or a scene's several) and a free gripper; reused for every
    trial on them.

    Attributes:
        assets: the objects, in the world's order; ``asset`` is the first.
        model, data: the MuJoCo model and its state.
        table_height_m: height of the table top [m].
    """

    def __init__(
        self,
        asset: ObjectAsset | Sequence[ObjectAsset],
        config: WorldConfig = WorldConfig(),
        grasp_config: FreeGraspConfig = FreeGraspConfig(),
    ) -> None:
        self.assets = (asset,) if isinstance(asset, ObjectAsset) else tuple(asset)
        self.asset = self.assets[0]
        self.grasp_config = grasp_config
        self.model = _compile(self.assets, config, grasp_config.weld_solref)
        self.data = mujoco.MjData(self.model)
        model = self.model
        table_top = model.geom("table_top")
        self.table_height_m = float(table_top.pos[2] + table_top.size[2])
        self._objects = [ObjectBody.of(model, a, i) for i, a in enumerate(self.assets)]
        self._target = 0
        hand_joint = model.joint(f"{HAND_BODY}_free")
        self._hand_qpos = slice(hand_joint.qposadr[0], hand_joint.qposadr[0] + 7)
        self._finger_qpos = np.array([model.joint(j).qposadr[0] for j in FINGER_JOINTS])
        self._gripper = model.actuator(GRIPPER_ACTUATOR).id
        self._mocap = int(model.body(MOCAP_BODY).mocapid[0])
        tcp = model.site(TCP_SITE)
        self._T_hand_tcp = pose_matrix(tcp.pos, tcp.quat)
        hand_id = model.body(HAND_BODY).id
        hand_bodies = {b for b in range(model.nbody) if body_in_subtree(model, b, hand_id)}
        self._hand_geoms = frozenset(
            g for g in range(model.ngeom) if int(model.geom_bodyid[g]) in hand_bodies
        )
        self._pad_geoms = tuple(model.geom(g).id for g in PAD_GEOMS)
        self._table_geoms = frozenset(model.geom(g).id for g in TABLE_GEOMS)

    # --- the queries grasp_succeeded asks of a world --------------------------------------

    def object_pose(self) -> ObjectPose:
        """The target object frame's position ``(3,)`` [m] and quaternion ``(4,)``
        (w, x, y, z)."""
        qpos = self.data.qpos[self._objects[self._target].qpos]
        return qpos[:3].copy(), qpos[3:].copy()

    def object_touches_pads(self) -> tuple[bool, bool]:
        """Whether the target object touches the (left, right) finger pad."""
        pairs = self._contacts()
        geoms = self._objects[self._target].geom_ids
        left, right = (
            any((pad in pair) and bool(geoms & set(pair)) for pair in pairs)
            for pad in self._pad_geoms
        )
        return left, right

    def hand_touches_table(self) -> bool:
        return any(
            (a in self._hand_geoms and b in self._table_geoms)
            or (b in self._hand_geoms and a in self._table_geoms)
            for a, b in self._contacts()
        )

    def _contacts(self) -> list[tuple[int, int]]:
        return [(int(a), int(b)) for a, b in self.data.contact.geom[: self.data.ncon]]

    # --- one trial -------------------------------------------------------------------------

    def _place_hand(self, T_world_tcp: np.ndarray, teleport: bool = False) -> None:
        T_world_hand = T_world_tcp @ np.linalg.inv(self._T_hand_tcp)
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, np.ascontiguousarray(T_world_hand[:3, :3]).reshape(9))
        self.data.mocap_pos[self._mocap] = T_world_hand[:3, 3]
        self.data.mocap_quat[self._mocap] = quat
        if teleport:
            self.data.qpos[self._hand_qpos] = np.concatenate([T_world_hand[:3, 3], quat])

    def _tick(self) -> None:
        mujoco.mj_step(self.model, self.data, nstep=self.grasp_config.control_every_n_steps)
        if not (np.all(np.isfinite(self.data.qpos)) and np.all(np.isfinite(self.data.qvel))):
            raise FloatingPointError("the simulation diverged")

    def _ticks(self, duration_s: float) -> int:
        dt = self.model.opt.timestep * self.grasp_config.control_every_n_steps
        return max(1, int(np.ceil(duration_s / dt)))

    def _move(self, T_start: np.ndarray, offset_m: np.ndarray, speed_m_s: float, check) -> None:
        n = self._ticks(float(np.linalg.norm(offset_m)) / speed_m_s)
        for k in range(1, n + 1):
            T = T_start.copy()
            T[:3, 3] += offset_m * k / n
            self._place_hand(T)
            self._tick()
            check()

    def try_grasp(
        self,
        object_position_m: np.ndarray,
        object_quat_wxyz: np.ndarray,
        grasp: GraspPose,
        believed_table_height_m: float | None = None,
    ) -> FreeGraspResult:
        """Put the (only) object at rest in the given pose, try ``grasp`` (world frame) and
        judge: :meth:`try_grasp_in_scene` of a one-object scene."""
        return self.try_grasp_in_scene(
            [(object_position_m, object_quat_wxyz)], 0, grasp, math.inf, believed_table_height_m
        )

    def try_grasp_in_scene(
        self,
        poses: Sequence[ObjectPose],
        target: int,
        grasp: GraspPose,
        neighbour_lift_m: float,
        believed_table_height_m: float | None = None,
    ) -> FreeGraspResult:
        """Put every object at rest in its pose (``poses``, in the world's order), try
        ``grasp`` (world frame) on object ``target`` and judge it there: a success that
        leaves another object ``neighbour_lift_m`` [m] or more above its rest height is the
        failure ``lifted_neighbour``.

        The fingertips are kept clear of a table believed at ``believed_table_height_m`` [m]
        (default: the true one). The state is reset completely first, so the outcome
        depends only on the arguments and the model (the objects' friction).
        """
        if len(poses) != len(self.assets) or not 0 <= target < len(self.assets):
            raise ValueError(
                f"need a pose for each of {len(self.assets)} objects and a target among them, "
                f"got {len(poses)} poses and target {target}"
            )
        config, model, data = self.grasp_config, self.model, self.data
        mujoco.mj_resetData(model, data)
        for body, (position_m, quat_wxyz) in zip(self._objects, poses, strict=True):
            data.qpos[body.qpos] = np.concatenate([position_m, quat_wxyz])
        self._target = target
        rest = np.asarray(poses[target][0], dtype=np.float64).copy()
        opening_m = float(
            np.clip(grasp.opening_m, config.execution.min_opening_m, GRIPPER_MAX_OPENING_M)
        )
        T_world_grasp = np.eye(4)
        T_world_grasp[:3, :3] = grasp.rotation()
        T_world_grasp[:3, 3] = grasp.position_m
        table_m = (
            self.table_height_m if believed_table_height_m is None else believed_table_height_m
        )
        depth_m = usable_grasp_depth_m(table_m, T_world_grasp, opening_m, config.execution)
        T_world_grasp[:3, 3] += depth_m * grasp.approach
        T_world_pregrasp = T_world_grasp.copy()
        T_world_pregrasp[:3, 3] -= config.standoff_m * grasp.approach
        self._place_hand(T_world_pregrasp, teleport=True)
        data.qpos[self._finger_qpos] = opening_m / 2.0
        data.ctrl[self._gripper] = opening_m
        mujoco.mj_forward(model, data)

        def before_closing() -> None:
            if self.hand_touches_table():
                raise _Failed(Failure.COLLISION)
            if np.linalg.norm(self.object_pose()[0] - rest) > config.execution.push_tolerance_m:
                raise _Failed(Failure.COLLISION)

        def no_check() -> None:
            pass

        try:
            before_closing()  # the pregrasp itself may be in the table
            self._move(
                T_world_pregrasp,
                config.standoff_m * grasp.approach,
                config.approach_speed_m_s,
                before_closing,
            )
            before_close_m = self.object_pose()[0]
            step_m = config.close_speed_m_s * model.opt.timestep * config.control_every_n_steps
            target_m = opening_m
            while target_m > 0.0:
                target_m = max(0.0, target_m - step_m)
                data.ctrl[self._gripper] = target_m
                self._tick()
            data.ctrl[self._gripper] = config.execution.squeeze_target_m
            for _ in range(self._ticks(config.squeeze_s)):
                self._tick()
            if not all(self.object_touches_pads()):
                raise _Failed(Failure.EMPTY_GRASP)
            drag_m = horizontal_drag_m(before_close_m, self.object_pose()[0])
            if drag_m > config.execution.drag_tolerance_m:
                raise _Failed(Failure.DRAGGED)
            execution = config.execution
            lift = np.array([0.0, 0.0, execution.lift_m])
            self._move(T_world_grasp, lift, execution.lift_speed_m_s, no_check)
            for _ in range(self._ticks(execution.hold_s)):
                self._tick()
            failure = (
                None
                if grasp_succeeded(self, float(rest[2]), execution.success_lift_m)
                else Failure.SLIPPED
            )
            if failure is None and self._lifts_a_neighbour(poses, neighbour_lift_m):
                failure = Failure.LIFTED_NEIGHBOUR
        except _Failed as failed:
            failure = failed.failure
        except (mujoco.FatalError, FloatingPointError):
            failure = Failure.PHYSICS_ERROR
        lift_m = float(self.object_pose()[0][2] - rest[2])
        return FreeGraspResult(failure is None, failure, lift_m, float(data.time))

    def _lifts_a_neighbour(self, poses: Sequence[ObjectPose], lift_m: float) -> bool:
        """Whether an object other than the target is ``lift_m`` [m] or more above its rest
        height in ``poses``."""
        return any(
            float(self.data.qpos[body.qpos][2]) - float(pose[0][2]) >= lift_m
            for index, (body, pose) in enumerate(zip(self._objects, poses, strict=True))
            if index != self._target
        )


class _Failed(Exception):
    def __init__(self, failure: Failure) -> None:
        super().__init__(failure.value)
        self.failure = failure
