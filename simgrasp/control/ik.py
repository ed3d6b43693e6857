"""Differential inverse kinematics of the left arm's TCP with mink.

The IK works on its own kinematic model of the arm (``scenes/baxter_left_arm.xml`` compiled
alone): the arm is attached to the world at the origin, so its frames coincide with the
world frame of :mod:`simgrasp.sim.world`, and the object's free joint never enters the QP.

Each iteration solves one QP (``mink.solve_ik`` with daqp) for a joint step that reduces the
TCP pose error (``FrameTask`` on the ``tcp`` site) while a weak ``PostureTask`` keeps the
arm near the ready posture (it picks the elbow in the arm's one redundant DoF), subject to
``ConfigurationLimit`` (joint ranges) and ``VelocityLimit`` (step size).
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import mink
import mujoco
import numpy as np

from simgrasp.objects.asset import ObjectAsset
from simgrasp.sim.robot import ARM_JOINTS, ARM_XML, TCP_SITE, ArmRestPoses
from simgrasp.sim.scene import build_world, scene_table_height_m
from simgrasp.sim.world import World, WorldConfig


@dataclass(frozen=True)
class IKConfig:
    """Settings of the IK solver.

    Attributes:
        position_tolerance_m: a solve has converged below this TCP position error [m] ...
        orientation_tolerance_rad: ... and this TCP orientation error [rad].
        max_iterations: iterations of a full solve before giving up.
        step_dt_s: integration step of one iteration [s]; with ``max_joint_speed_rad_s`` it
            bounds how far one iteration may move a joint.
        max_joint_speed_rad_s: velocity limit of every arm joint [rad/s].
        posture_cost: weight of the posture task relative to the frame task (cost 1).
        damping: Levenberg-Marquardt damping of the QP.
    """

    position_tolerance_m: float = 0.5e-3
    orientation_tolerance_rad: float = float(np.deg2rad(0.5))
    max_iterations: int = 60
    step_dt_s: float = 0.1
    max_joint_speed_rad_s: float = 3.0
    posture_cost: float = 1e-2
    damping: float = 1e-4


@dataclass(frozen=True)
class IKResult:
    """The outcome of one IK solve.

    Attributes:
        arm_qpos: ``(7,)`` joint angles [rad] reached.
        position_error_m: TCP position error at ``arm_qpos`` [m].
        orientation_error_rad: TCP orientation error (angle of the residual rotation) [rad].
        converged: both errors below the tolerances of the :class:`IKConfig` used.
        iterations: QP iterations used.
    """

    arm_qpos: np.ndarray
    position_error_m: float
    orientation_error_rad: float
    converged: bool
    iterations: int

    def within(self, position_tolerance_m: float, orientation_tolerance_rad: float) -> bool:
        """Whether both errors are within the given tolerances."""
        return (
            self.position_error_m <= position_tolerance_m
            and self.orientation_error_rad <= orientation_tolerance_rad
        )


#: Baxter's "neutral" arm posture [rad], the seed from which the ready pose is solved.
NEUTRAL_ARM_QPOS = np.array([0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0])


def pose_errors(T_world_target: np.ndarray, T_world_actual: np.ndarray) -> tuple[float, float]:
    """Position error [m] and orientation error [rad] between two ``(4, 4)`` poses."""
    position_error_m = float(np.linalg.norm(T_world_target[:3, 3] - T_world_actual[:3, 3]))
    R_err = T_world_target[:3, :3].T @ T_world_actual[:3, :3]
    cos_angle = np.clip((np.trace(R_err) - 1.0) / 2.0, -1.0, 1.0)
    return position_error_m, float(np.arccos(cos_angle))


def flip_about_approach(T_world_tcp: np.ndarray) -> np.ndarray:
    """The same parallel grasp with the TCP yawed by 180 degrees about its approach (z)."""
    T = T_world_tcp.copy()
    T[:3, :2] = -T[:3, :2]
    return T


@functools.lru_cache(maxsize=1)
def _arm_model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(ARM_XML))


class ArmIK:
    """IK of the TCP site over the arm's seven joints (fingers held where they are)."""

    def __init__(self, config: IKConfig = IKConfig()) -> None:
        self.config = config
        self.model = _arm_model()
        self.configuration = mink.Configuration(self.model)
        self._arm_qpos_ids = np.array([self.model.joint(j).qposadr[0] for j in ARM_JOINTS])
        self._tcp_site_id = self.model.site(TCP_SITE).id
        self.frame_task = mink.FrameTask(
            frame_name=TCP_SITE, frame_type="site", position_cost=1.0, orientation_cost=1.0
        )
        self.posture_task = mink.PostureTask(self.model, cost=config.posture_cost)
        self.limits = [
            mink.ConfigurationLimit(self.model),
            mink.VelocityLimit(self.model, {j: config.max_joint_speed_rad_s for j in ARM_JOINTS}),
        ]
        self._posture_qpos = self.model.qpos0.copy()

    def _full_qpos(self, arm_qpos: np.ndarray) -> np.ndarray:
        q = self.model.qpos0.copy()
        q[self._arm_qpos_ids] = arm_qpos
        return q

    def set_posture(self, arm_qpos: np.ndarray) -> None:
        """The joint angles ``(7,)`` [rad] the posture task pulls toward."""
        self._posture_qpos = self._full_qpos(arm_qpos)
        self.posture_task.set_target(self._posture_qpos)

    def T_world_tcp(self, arm_qpos: np.ndarray) -> np.ndarray:
        """``(4, 4)`` forward kinematics of the TCP at joint angles ``(7,)`` [rad]."""
        self.configuration.update(self._full_qpos(arm_qpos))
        return self._current_T_world_tcp()

    def _current_T_world_tcp(self) -> np.ndarray:
        data = self.configuration.data
        T = np.eye(4)
        T[:3, :3] = data.site_xmat[self._tcp_site_id].reshape(3, 3)
        T[:3, 3] = data.site_xpos[self._tcp_site_id]
        return T

    def iterate(
        self, T_world_tcp: np.ndarray, arm_qpos: np.ndarray, n_iterations: int = 1
    ) -> np.ndarray:
        """``n_iterations`` QP steps from ``arm_qpos`` toward the target; new ``(7,)``."""
        self.configuration.update(self._full_qpos(arm_qpos))
        self.frame_task.set_target(mink.SE3.from_matrix(T_world_tcp))
        tasks = [self.frame_task, self.posture_task]
        dt = self.config.step_dt_s
        for _ in range(n_iterations):
            velocity = mink.solve_ik(
                self.configuration,
                tasks,
                dt,
                solver="daqp",
                damping=self.config.damping,
                limits=self.limits,
            )
            self.configuration.integrate_inplace(velocity, dt)
        return self.configuration.q[self._arm_qpos_ids].copy()

    def solve(self, T_world_tcp: np.ndarray, start_arm_qpos: np.ndarray) -> IKResult:
        """Iterate from ``start_arm_qpos`` until the TCP reaches ``T_world_tcp`` ``(4, 4)``
        within the tolerances, or ``max_iterations`` pass."""
        cfg = self.config
        self.configuration.update(self._full_qpos(start_arm_qpos))
        self.frame_task.set_target(mink.SE3.from_matrix(T_world_tcp))
        tasks = [self.frame_task, self.posture_task]
        iterations = 0
        while True:
            position_error_m, orientation_error_rad = pose_errors(
                T_world_tcp, self._current_T_world_tcp()
            )
            converged = (
                position_error_m <= cfg.position_tolerance_m
                and orientation_error_rad <= cfg.orientation_tolerance_rad
            )
            if converged or iterations >= cfg.max_iterations:
                break
            velocity = mink.solve_ik(
                self.configuration,
                tasks,
                cfg.step_dt_s,
                solver="daqp",
                damping=cfg.damping,
                limits=self.limits,
            )
            self.configuration.integrate_inplace(velocity, cfg.step_dt_s)
            iterations += 1
        return IKResult(
            arm_qpos=self.configuration.q[self._arm_qpos_ids].copy(),
            position_error_m=position_error_m,
            orientation_error_rad=orientation_error_rad,
            converged=converged,
            iterations=iterations,
        )

    def solve_either_yaw(
        self, T_world_tcp: np.ndarray, start_arm_qpos: np.ndarray
    ) -> tuple[IKResult, bool]:
        """Solve for the target and for it yawed by 180 degrees about the approach (the
        same parallel grasp); returns the better result and whether it is the flipped one.

        Better = converged first, then the smaller joint-space move from the start.
        """
        results = [
            self.solve(T_world_tcp, start_arm_qpos),
            self.solve(flip_about_approach(T_world_tcp), start_arm_qpos),
        ]

        def rank(r: IKResult) -> tuple[bool, float]:
            if r.converged:
                return (False, float(np.abs(r.arm_qpos - start_arm_qpos).max()))
            return (True, r.position_error_m + 0.1 * r.orientation_error_rad)

        best = min(range(2), key=lambda i: rank(results[i]))
        return results[best], best == 1


def T_world_ready_tcp(config: WorldConfig, table_height_m: float = 0.0) -> np.ndarray:
    """``(4, 4)`` the ready TCP pose: ``ready_height_m`` above the workspace centre,
    approach (z) pointing straight down, jaw axis (x) along the world's y axis."""
    T = np.eye(4)
    T[:3, :3] = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    T[:3, 3] = config.workspace_center_world_m(table_height_m) + [0.0, 0.0, config.ready_height_m]
    return T


def T_world_clear_tcp(config: WorldConfig, table_height_m: float = 0.0) -> np.ndarray:
    """``(4, 4)`` the camera-clear TCP pose: at ``clear_tcp_position_m`` (beside the
    workspace, out of the head camera's view), pointing down."""
    T = T_world_ready_tcp(config, table_height_m)
    T[:3, 3] = np.asarray(config.clear_tcp_position_m) + [0.0, 0.0, table_height_m]
    return T


def _solve_rest_pose(T_world_tcp: np.ndarray, seed_arm_qpos: np.ndarray, what: str) -> np.ndarray:
    ik = ArmIK(
        IKConfig(
            max_iterations=300,
            position_tolerance_m=1e-5,
            orientation_tolerance_rad=1e-5,
            posture_cost=1e-3,
        )
    )
    ik.set_posture(seed_arm_qpos)
    result, _ = ik.solve_either_yaw(T_world_tcp, seed_arm_qpos)
    if not result.within(1e-4, 1e-3):
        raise RuntimeError(
            f"the {what} TCP position {np.round(T_world_tcp[:3, 3], 3).tolist()} is out of "
            f"reach (IK error {result.position_error_m * 1e3:.1f} mm, "
            f"{np.rad2deg(result.orientation_error_rad):.1f} deg); change the WorldConfig"
        )
    arm_qpos = result.arm_qpos
    arm_qpos.setflags(write=False)
    return arm_qpos


@functools.lru_cache(maxsize=8)
def ready_arm_qpos(config: WorldConfig, table_height_m: float = 0.0) -> np.ndarray:
    """``(7,)`` joint angles [rad] of the ready pose (:func:`T_world_ready_tcp`), solved
    once from Baxter's neutral posture and cached (read-only)."""
    return _solve_rest_pose(T_world_ready_tcp(config, table_height_m), NEUTRAL_ARM_QPOS, "ready")


@functools.lru_cache(maxsize=8)
def clear_arm_qpos(config: WorldConfig, table_height_m: float = 0.0) -> np.ndarray:
    """``(7,)`` joint angles [rad] of the camera-clear pose (:func:`T_world_clear_tcp`),
    solved once from the ready pose (so the move between them is short) and cached."""
    ready = ready_arm_qpos(config, table_height_m)
    return _solve_rest_pose(T_world_clear_tcp(config, table_height_m), ready, "camera-clear")


def arm_rest_poses(config: WorldConfig) -> ArmRestPoses:
    """The ready and camera-clear configurations of the arm for ``config`` on the scene's
    table (solved once per config and cached)."""
    table_height_m = scene_table_height_m()
    return ArmRestPoses(
        ready_qpos=ready_arm_qpos(config, table_height_m),
        clear_qpos=clear_arm_qpos(config, table_height_m),
    )


def build_arm_world(
    obj: ObjectAsset | Sequence[ObjectAsset] | None,
    config: WorldConfig = WorldConfig(),
    before_compile: Callable[[mujoco.MjSpec], None] | None = None,
) -> World:
    """:func:`simgrasp.sim.scene.build_world` with the arm's rest poses solved here."""
    return build_world(obj, arm_rest_poses(config), config, before_compile)
