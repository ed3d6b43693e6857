"""Execute one grasp in the world: ready -> pregrasp -> approach -> close -> lift -> hold.

The arm moves by streaming IK solutions to its position actuators: every
``ik_every_n_steps`` physics steps the TCP target advances along a straight Cartesian
segment (:mod:`simgrasp.control.trajectory`), one IK iteration moves the commanded joint
angles toward it, and the physics steps on. The command sent to the actuators leads the
IK solution by ``(kv / kp) * qdot_ref`` to cancel the position actuators' damping lag, and
the gripper closes by running its commanded opening down at ``close_speed_m_s``, so the
pads meet the object gently before the squeeze builds up to the force limit.

Reachability is decided up front: the grasp and pregrasp poses are solved in full (both jaw
yaws; a parallel grasp is symmetric) and a grasp whose IK error exceeds the tolerance fails
as ``unreachable`` before the arm moves.

Failures, in the order they are checked (:class:`simgrasp.grasp.outcome.Failure`):
``unreachable`` (IK error above tolerance for pregrasp or grasp), ``collision`` (the arm
or gripper touches the table, or the object moved more than ``push_tolerance_m`` before
the fingers closed), ``empty_grasp`` (after closing, the object does not touch both pads),
``dragged`` (closing moved the object more than ``drag_tolerance_m`` across the table: a
real gripper would have shoved it, and a grasp that only works by dragging is not one),
``slipped`` (held after closing, but :func:`grasp_succeeded` is false at the end of the
hold), ``landed_on_top`` (instead of ``slipped`` when no pad contact after closing pressed
along the jaw axis: the fingers came down on the object rather than beside it),
``physics_error`` (NaN, a MuJoCo warning or exception).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

import mujoco
import numpy as np

from simgrasp.control.ik import ArmIK, IKConfig, IKResult
from simgrasp.control.trajectory import CartesianSegment, smoothstep
from simgrasp.grasp.outcome import Failure
from simgrasp.grasp.pose import GraspPose
from simgrasp.phase_timer import PhaseTimer
from simgrasp.sim.robot import FINGERTIP_BEYOND_TCP_M, GRIPPER_MAX_OPENING_M
from simgrasp.sim.world import World

#: Phases of an execution, in order; ``ExecutionResult.phase_timings_s`` uses these keys.
PHASES = ("plan", "ready", "pregrasp", "approach", "close", "lift", "hold")

#: Called every control tick (``ik_every_n_steps`` physics steps) with the world and the
#: name of the current phase; for videos and logs.
Recorder = Callable[[World, str], None]

#: Half extents of one finger, pad included, beside the TCP [m]: along the jaw axis beyond
#: half the opening, and across it. Used to keep the fingertips clear of the table.
_FINGER_OUTER_M = 0.012
_FINGER_HALF_WIDTH_M = 0.010


class JudgedWorld(Protocol):
    """What :func:`grasp_succeeded` asks of a world: the arm's
    :class:`~simgrasp.sim.world.World` or the free gripper's
    :class:`~simgrasp.control.free_gripper.FreeGripperWorld`."""

    def object_pose(self) -> tuple[np.ndarray, np.ndarray]: ...

    def object_touches_pads(self) -> tuple[bool, bool]: ...


@dataclass(frozen=True)
class ExecutionConfig:
    """How a grasp is executed and judged.

    Attributes:
        standoff_m: pregrasp distance back from the grasp pose along -approach [m].
        grasp_depth_m: how far the TCP goes beyond the grasp point along the approach [m]
            (the grasp point is the visible top; the pads should straddle the object).
        fingertip_clearance_m: the fingertips stay at least this far above the table [m];
            the grasp depth is reduced to respect it.
        min_opening_m: the pre-shape opening is at least this [m] (and at most the
            gripper's maximum).
        lift_m: lift height after closing [m].
        hold_s: time the object is held up before judging [s].
        close_speed_m_s: rate at which the commanded opening shrinks while closing [m/s]:
            the fingers meet the object slowly, then the squeeze builds up to the
            actuator's force limit as the command runs on to ``squeeze_target_m``.
        close_s: time the fingers keep squeezing after the command has run down [s].
        settle_s: pause at the end of each move for the arm to catch up [s].
        move_speed_m_s: TCP speed from the ready pose to the pregrasp [m/s].
        approach_speed_m_s: TCP speed along the grasp vector [m/s].
        lift_speed_m_s: TCP speed of the lift [m/s].
        angular_speed_rad_s: TCP turning speed [rad/s].
        joint_speed_rad_s: joint speed of the move to the ready pose [rad/s].
        ik_every_n_steps: physics steps per control tick (one IK iteration each).
        position_tolerance_m: IK position error above which a pose is unreachable [m].
        orientation_tolerance_rad: IK orientation error above which it is unreachable [rad].
        push_tolerance_m: object displacement before closing that counts as a collision [m].
        drag_tolerance_m: horizontal object displacement during closing above which the
            grasp fails as ``dragged`` [m].
        success_lift_m: the object must end at least this far above its rest height [m].
        squeeze_target_m: gripper opening target when closing [m]; negative, so the
            actuator squeezes with its full force limit whatever the object's width.
    """

    standoff_m: float = 0.10
    grasp_depth_m: float = 0.02
    fingertip_clearance_m: float = 0.004
    min_opening_m: float = 0.02
    lift_m: float = 0.15
    hold_s: float = 1.0
    close_speed_m_s: float = 0.1
    close_s: float = 0.3
    settle_s: float = 0.15
    move_speed_m_s: float = 0.4
    approach_speed_m_s: float = 0.15
    lift_speed_m_s: float = 0.2
    angular_speed_rad_s: float = 2.0
    joint_speed_rad_s: float = 1.5
    ik_every_n_steps: int = 5
    position_tolerance_m: float = 0.005
    orientation_tolerance_rad: float = float(np.deg2rad(3.0))
    push_tolerance_m: float = 0.01
    drag_tolerance_m: float = 0.01
    success_lift_m: float = 0.10
    squeeze_target_m: float = -0.03


@dataclass(frozen=True)
class ExecutionResult:
    """What happened when a grasp was executed.

    Attributes:
        success: the object ended lifted and held (see :func:`grasp_succeeded`).
        failure: why it failed, None on success.
        phase_timings_s: wall-clock seconds per phase of :data:`PHASES` that ran.
        ik_position_error_m: planned IK position error per target (``pregrasp``, ``grasp``).
        ik_orientation_error_rad: planned IK orientation error per target.
        jaw_flipped: the executed TCP was the grasp yawed by 180 degrees.
        grasp_depth_m: depth actually used beyond the grasp point [m].
        object_rest_height_m: height of the object frame before the grasp [m].
        object_final_height_m: its height at the end [m].
        lift_m: final minus rest height [m].
        drag_m: horizontal distance the object moved while the gripper closed [m]; NaN if
            it never closed.
        sim_time_s: simulated time the execution took [s].
        detail: one human-readable line about the outcome.
    """

    success: bool
    failure: Failure | None
    phase_timings_s: dict[str, float] = field(default_factory=dict)
    ik_position_error_m: dict[str, float] = field(default_factory=dict)
    ik_orientation_error_rad: dict[str, float] = field(default_factory=dict)
    jaw_flipped: bool = False
    grasp_depth_m: float = 0.0
    object_rest_height_m: float = float("nan")
    object_final_height_m: float = float("nan")
    lift_m: float = float("nan")
    drag_m: float = float("nan")
    sim_time_s: float = 0.0
    detail: str = ""

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready form (failure as its string value, floats rounded)."""
        return {
            "success": self.success,
            "failure": None if self.failure is None else self.failure.value,
            "phase_timings_s": {k: round(v, 6) for k, v in self.phase_timings_s.items()},
            "ik_position_error_m": {k: round(v, 6) for k, v in self.ik_position_error_m.items()},
            "ik_orientation_error_rad": {
                k: round(v, 6) for k, v in self.ik_orientation_error_rad.items()
            },
            "jaw_flipped": self.jaw_flipped,
            "grasp_depth_m": round(self.grasp_depth_m, 6),
            "object_rest_height_m": round(self.object_rest_height_m, 6),
            "object_final_height_m": round(self.object_final_height_m, 6),
            "lift_m": round(self.lift_m, 6),
            "drag_m": round(self.drag_m, 6),
            "sim_time_s": round(self.sim_time_s, 6),
            "detail": self.detail,
        }


#: A pad contact whose normal is within this angle of the jaw axis presses the object
#: between the fingers; one from above (along the approach) does not [rad].
SQUEEZE_CONE_RAD = np.deg2rad(60.0)


def pads_squeeze(world: World, jaw_axis_world: np.ndarray) -> bool:
    """Whether some pad-object contact presses along ``jaw_axis_world`` (3,), i.e. the object
    is between the fingers rather than under them."""
    normals = world.pad_object_contact_normals()
    return bool(np.any(np.abs(normals @ jaw_axis_world) >= np.cos(SQUEEZE_CONE_RAD)))


def horizontal_drag_m(start_m: np.ndarray, end_m: np.ndarray) -> float:
    """How far [m] the object moved across the table between two positions ``(3,)``."""
    return float(np.linalg.norm(np.asarray(end_m)[:2] - np.asarray(start_m)[:2]))


def grasp_succeeded(world: JudgedWorld, rest_height_m: float, min_lift_m: float) -> bool:
    """THE success judgement: the object is at least ``min_lift_m`` above its rest height
    ``rest_height_m`` [m] and touches both finger pads."""
    height_m = float(world.object_pose()[0][2])
    return height_m - rest_height_m >= min_lift_m and all(world.object_touches_pads())


def judge_closing(
    world: JudgedWorld, before_m: np.ndarray, drag_tolerance_m: float
) -> tuple[Failure | None, float]:
    """The judgement once the gripper has closed: ``EMPTY_GRASP`` unless the object touches
    both finger pads, else ``DRAGGED`` if it moved more than ``drag_tolerance_m`` [m] across
    the table from ``before_m`` (its position ``(3,)`` [m] in the world frame before closing),
    else None; and that horizontal drag [m]."""
    drag_m = horizontal_drag_m(before_m, world.object_pose()[0])
    if not all(world.object_touches_pads()):
        return Failure.EMPTY_GRASP, drag_m
    if drag_m > drag_tolerance_m:
        return Failure.DRAGGED, drag_m
    return None, drag_m


def usable_grasp_depth_m(
    table_height_m: float, T_world_grasp: np.ndarray, opening_m: float, config: ExecutionConfig
) -> float:
    """The depth [m] to push the TCP beyond the grasp point along the approach: the
    configured depth, reduced so that every fingertip corner stays ``fingertip_clearance_m``
    above the table top at ``table_height_m`` [m] as the robot believes it to be (it may come
    out negative: the TCP then stops short of the point)."""
    R = T_world_grasp[:3, :3]
    approach_z = float(R[2, 2])
    if approach_z >= -1e-6:  # horizontal or upward approach: the table does not limit depth
        return config.grasp_depth_m
    half_span = 0.5 * opening_m + _FINGER_OUTER_M
    corners = np.array(
        [
            [sx * half_span, sy * _FINGER_HALF_WIDTH_M, FINGERTIP_BEYOND_TCP_M]
            for sx in (-1, 1)
            for sy in (-1, 1)
        ]
    )  # (4, 3) in the TCP frame
    lowest_corner_z = float(T_world_grasp[2, 3] + (corners @ R.T)[:, 2].min())
    floor_z = table_height_m + config.fingertip_clearance_m
    max_depth_m = (lowest_corner_z - floor_z) / -approach_z
    return float(min(config.grasp_depth_m, max_depth_m))


class _Abort(Exception):
    def __init__(self, failure: Failure, detail: str) -> None:
        super().__init__(detail)
        self.failure = failure
        self.detail = detail


class _Executor:
    """The state of one execution: commanded joints, the IK, the checks per tick."""

    def __init__(self, world: World, config: ExecutionConfig, recorder: Recorder | None):
        self.world = world
        self.config = config
        self.recorder = recorder
        self.ik = ArmIK(IKConfig())
        self.ready_qpos = world.rest_poses.ready_qpos
        self.ik.set_posture(self.ready_qpos)
        self.q_cmd = world.arm_qpos()
        self._q_cmd_previous = self.q_cmd.copy()
        # position actuators: force = kp (ctrl - q) - kv qdot; leading the command by
        # (kv / kp) qdot_ref cancels the damping's lag when tracking a moving target
        ids = world.arm_actuator_ids
        self._lead_s = -world.model.actuator_biasprm[ids, 2] / world.model.actuator_gainprm[ids, 0]
        self.dt_tick = world.model.opt.timestep * config.ik_every_n_steps
        self.phase = "plan"
        self.object_start = world.object_pose()[0]
        self.watch_table = True
        self.watch_push = True
        self.drag_m = float("nan")

    def tick(self) -> None:
        world = self.world
        qdot_ref = (self.q_cmd - self._q_cmd_previous) / self.dt_tick
        self._q_cmd_previous = self.q_cmd.copy()
        world.data.ctrl[world.arm_actuator_ids] = self.q_cmd + self._lead_s * qdot_ref
        world.step(self.config.ik_every_n_steps)
        if world.has_diverged():
            raise _Abort(Failure.PHYSICS_ERROR, f"simulation diverged during {self.phase}")
        if self.watch_table and world.robot_touches_table():
            raise _Abort(Failure.COLLISION, f"the robot touched the table during {self.phase}")
        if self.watch_push:
            moved_m = float(np.linalg.norm(world.object_pose()[0] - self.object_start))
            if moved_m > self.config.push_tolerance_m:
                raise _Abort(
                    Failure.COLLISION,
                    f"the object was pushed {moved_m * 1e3:.0f} mm during {self.phase}",
                )
        if self.recorder is not None:
            self.recorder(world, self.phase)

    def wait(self, duration_s: float) -> None:
        for _ in range(max(1, int(round(duration_s / self.dt_tick)))):
            self.tick()

    def close_gripper(self, opening_m: float) -> None:
        """Run the commanded opening down to the squeeze target, then keep squeezing."""
        config, actuator = self.config, self.world.gripper_actuator_id
        step_m = config.close_speed_m_s * self.dt_tick
        target_m = opening_m
        while target_m > config.squeeze_target_m:
            target_m = max(config.squeeze_target_m, target_m - step_m)
            self.world.data.ctrl[actuator] = target_m
            self.tick()
        self.wait(config.close_s)

    def move_joints(self, q_goal: np.ndarray) -> None:
        q_start = self.q_cmd.copy()
        duration_s = float(np.abs(q_goal - q_start).max()) / self.config.joint_speed_rad_s
        n_ticks = int(np.ceil(duration_s / self.dt_tick))
        for k in range(1, n_ticks + 1):
            s = smoothstep(k / n_ticks)
            self.q_cmd = (1.0 - s) * q_start + s * q_goal
            self.tick()
        self.q_cmd = q_goal.copy()
        self.wait(self.config.settle_s)

    def move_cartesian(self, T_world_end: np.ndarray, speed_m_s: float) -> IKResult:
        """Stream IK along a straight line from the current commanded TCP pose."""
        segment = CartesianSegment(self.ik.T_world_tcp(self.q_cmd), T_world_end)
        duration_s = segment.duration_s(speed_m_s, self.config.angular_speed_rad_s)
        n_ticks = max(1, int(np.ceil(duration_s / self.dt_tick)))
        for k in range(1, n_ticks + 1):
            self.q_cmd = self.ik.iterate(segment.pose(smoothstep(k / n_ticks)), self.q_cmd)
            self.tick()
        final = self.ik.solve(T_world_end, self.q_cmd)
        self.q_cmd = final.arm_qpos
        self.wait(self.config.settle_s)
        return final


def _T_world_tcp(grasp: GraspPose, depth_m: float) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = grasp.rotation()
    T[:3, 3] = grasp.position_m + depth_m * grasp.approach
    return T


def _standoff(T_world_grasp: np.ndarray, standoff_m: float) -> np.ndarray:
    T = T_world_grasp.copy()
    T[:3, 3] -= standoff_m * T_world_grasp[:3, 2]
    return T


@dataclass(frozen=True)
class _GraspPlan:
    """The planned TCP poses of one grasp and the IK solutions that reach them (world frame).

    Attributes:
        T_world_grasp, T_world_pregrasp: ``(4, 4)`` TCP targets; the pregrasp stands
            ``standoff_m`` back along the approach.
        grasp_ik, pregrasp_ik: the IK solutions (from the ready pose; the pregrasp's from the
            grasp's where that failed).
        flipped: the grasp is executed yawed by 180 degrees (the IK preferred it).
        depth_m: how far the TCP goes beyond the grasp point along the approach [m].
    """

    T_world_grasp: np.ndarray
    T_world_pregrasp: np.ndarray
    grasp_ik: IKResult
    pregrasp_ik: IKResult
    flipped: bool
    depth_m: float

    def check_reachable(self, config: ExecutionConfig) -> None:
        """Raise ``_Abort(UNREACHABLE)`` if either pose's IK error is above tolerance."""
        for name, result in (("pregrasp", self.pregrasp_ik), ("grasp", self.grasp_ik)):
            if not result.within(config.position_tolerance_m, config.orientation_tolerance_rad):
                raise _Abort(
                    Failure.UNREACHABLE,
                    f"IK cannot reach the {name} pose (error "
                    f"{result.position_error_m * 1e3:.1f} mm, "
                    f"{np.rad2deg(result.orientation_error_rad):.1f} deg)",
                )


def _plan_grasp(
    ex: _Executor,
    grasp: GraspPose,
    table_height_m: float,
    opening_m: float,
    config: ExecutionConfig,
) -> _GraspPlan:
    """The grasp pose (both jaw yaws) solved from the ready pose, then its pregrasp: from the
    ready pose too, or, where that local solve ends outside the execution's tolerance, from
    the grasp's solution, ``standoff_m`` away."""
    depth_m = usable_grasp_depth_m(table_height_m, _T_world_tcp(grasp, 0.0), opening_m, config)
    T_world_grasp = _T_world_tcp(grasp, depth_m)
    grasp_ik, flipped = ex.ik.solve_either_yaw(T_world_grasp, ex.ready_qpos)
    if flipped:
        T_world_grasp = _T_world_tcp(grasp.flipped(), depth_m)
    T_world_pregrasp = _standoff(T_world_grasp, config.standoff_m)
    pregrasp_ik = ex.ik.solve(T_world_pregrasp, ex.ready_qpos)
    if not pregrasp_ik.within(config.position_tolerance_m, config.orientation_tolerance_rad):
        pregrasp_ik = ex.ik.solve(T_world_pregrasp, grasp_ik.arm_qpos)
    return _GraspPlan(T_world_grasp, T_world_pregrasp, grasp_ik, pregrasp_ik, flipped, depth_m)


def _reach(
    ex: _Executor, plan: _GraspPlan, opening_m: float, config: ExecutionConfig, timer: PhaseTimer
) -> IKResult:
    """Ready -> pregrasp (gripper opened to ``opening_m``) -> approach; returns the IK result
    at the grasp pose."""
    ex.phase = "ready"
    ex.move_joints(ex.ready_qpos)
    timer.lap("ready")

    ex.phase = "pregrasp"
    ex.world.data.ctrl[ex.world.gripper_actuator_id] = opening_m
    ex.move_cartesian(plan.T_world_pregrasp, config.move_speed_m_s)
    timer.lap("pregrasp")

    ex.phase = "approach"
    reached = ex.move_cartesian(plan.T_world_grasp, config.approach_speed_m_s)
    timer.lap("approach")
    return reached


def _close(ex: _Executor, plan: _GraspPlan, opening_m: float, timer: PhaseTimer) -> bool:
    """Close the gripper; whether the pads squeeze the object along the jaw axis
    (``_Abort(EMPTY_GRASP)`` if they do not both touch it, ``_Abort(DRAGGED)`` if closing
    moved it more than ``drag_tolerance_m`` across the table)."""
    world = ex.world
    ex.phase = "close"
    ex.watch_push = False  # closing may move the object onto the jaw centre, a little
    before_m = world.object_pose()[0]
    ex.close_gripper(opening_m)
    failure, ex.drag_m = judge_closing(world, before_m, ex.config.drag_tolerance_m)
    timer.lap("close")
    if failure is Failure.EMPTY_GRASP:
        left, right = world.object_touches_pads()
        raise _Abort(
            Failure.EMPTY_GRASP,
            f"the fingers closed to {world.gripper_opening_m() * 1e3:.0f} mm without "
            f"holding the object (left pad {left}, right pad {right})",
        )
    if failure is Failure.DRAGGED:
        raise _Abort(
            Failure.DRAGGED,
            f"closing dragged the object {ex.drag_m * 1e3:.0f} mm across the table "
            f"(tolerance {ex.config.drag_tolerance_m * 1e3:.0f} mm)",
        )
    return pads_squeeze(world, plan.T_world_grasp[:3, 0])


def _lift_and_judge(
    ex: _Executor, rest_height_m: float, squeezed: bool, config: ExecutionConfig, timer: PhaseTimer
) -> tuple[Failure | None, str]:
    """Lift ``lift_m``, hold ``hold_s``, and judge: the failure (None on success) and a line."""
    world = ex.world
    ex.phase = "lift"
    ex.watch_table = False  # the held object may touch the table as it leaves it
    T_world_lifted = ex.ik.T_world_tcp(ex.q_cmd)
    T_world_lifted[2, 3] += config.lift_m
    ex.move_cartesian(T_world_lifted, config.lift_speed_m_s)
    timer.lap("lift")

    ex.phase = "hold"
    ex.wait(config.hold_s)
    timer.lap("hold")
    if grasp_succeeded(world, rest_height_m, config.success_lift_m):
        return None, "lifted and held"
    height_m = float(world.object_pose()[0][2])
    how = "held after closing" if squeezed else "touched from above by the pads"
    return Failure.SLIPPED if squeezed else Failure.LANDED_ON_TOP, (
        f"the object was {how} but ended {(height_m - rest_height_m) * 1e3:.0f} mm above its "
        f"rest height, pads touching {world.object_touches_pads()}"
    )


def execute_grasp(
    world: World,
    grasp: GraspPose,
    table_height_m: float,
    config: ExecutionConfig = ExecutionConfig(),
    recorder: Recorder | None = None,
) -> ExecutionResult:
    """Execute ``grasp`` (in the world frame) with the arm and judge the outcome; the
    fingertips are kept clear of a table top believed to be at ``table_height_m`` [m].

    The world should hold a settled object; the arm starts wherever it is (normally the
    ready pose of :meth:`World.reset`) and first moves to the ready pose in joint space.
    """
    ik_pos: dict[str, float] = {}
    ik_rot: dict[str, float] = {}
    sim_start_s = world.time_s
    rest_height_m = float(world.object_pose()[0][2])
    opening_m = float(np.clip(grasp.opening_m, config.min_opening_m, GRIPPER_MAX_OPENING_M))
    ex = _Executor(world, config, recorder)
    plan: _GraspPlan | None = None
    failure: Failure | None = None
    detail = ""
    timer = PhaseTimer()
    try:
        plan = _plan_grasp(ex, grasp, table_height_m, opening_m, config)
        for name, result in (("pregrasp", plan.pregrasp_ik), ("grasp", plan.grasp_ik)):
            ik_pos[name] = result.position_error_m
            ik_rot[name] = result.orientation_error_rad
        timer.lap("plan")
        plan.check_reachable(config)
        reached = _reach(ex, plan, opening_m, config, timer)
        ik_pos["approach"] = reached.position_error_m
        ik_rot["approach"] = reached.orientation_error_rad
        squeezed = _close(ex, plan, opening_m, timer)
        failure, detail = _lift_and_judge(ex, rest_height_m, squeezed, config, timer)
    except _Abort as abort:
        timer.lap(ex.phase)
        failure, detail = abort.failure, abort.detail
    except (mujoco.FatalError, ValueError, FloatingPointError) as error:
        timer.lap(ex.phase)
        failure, detail = Failure.PHYSICS_ERROR, f"{type(error).__name__}: {error}"

    final_height_m = float(world.object_pose()[0][2])
    return ExecutionResult(
        success=failure is None,
        failure=failure,
        phase_timings_s=timer.seconds,
        ik_position_error_m=ik_pos,
        ik_orientation_error_rad=ik_rot,
        jaw_flipped=plan is not None and plan.flipped,
        grasp_depth_m=plan.depth_m if plan is not None else 0.0,
        object_rest_height_m=rest_height_m,
        object_final_height_m=final_height_m,
        lift_m=final_height_m - rest_height_m,
        drag_m=ex.drag_m,
        sim_time_s=world.time_s - sim_start_s,
        detail=detail,
    )
