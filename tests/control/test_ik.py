"""IK of the TCP: reach over the workspace, and the helpers' geometry."""

from __future__ import annotations

import numpy as np
import pytest

import simgrasp.control as control
from simgrasp.control import (
    ArmIK,
    IKConfig,
    T_world_clear_tcp,
    T_world_ready_tcp,
    build_arm_world,
    clear_arm_qpos,
    flip_about_approach,
    pose_errors,
    ready_arm_qpos,
)
from simgrasp.grasp.pose import GraspPose
from simgrasp.sim.world import WorldConfig

pytestmark = pytest.mark.sim  # every test here drives MuJoCo

#: Of the sampled workspace poses, at least this fraction must be reached within 2 mm, 2 deg.
MIN_REACH_RATE = 0.90


def test_every_public_name_imports():
    for name in control.__all__:
        assert getattr(control, name) is not None


def _sample_workspace_pose(rng: np.random.Generator, config: WorldConfig) -> np.ndarray:
    """A grasp-like TCP pose: in the workspace square 2-6 cm above the table, approach
    tilted up to 30 degrees from straight down in a random direction, random jaw yaw."""
    half = 0.5 * config.workspace_size_m
    xy = np.asarray(config.workspace_center_m) + rng.uniform(-half, half, size=2)
    tilt = rng.uniform(0.0, np.deg2rad(30.0))
    azimuth = rng.uniform(-np.pi, np.pi)
    approach = np.array(
        [np.sin(tilt) * np.cos(azimuth), np.sin(tilt) * np.sin(azimuth), -np.cos(tilt)]
    )
    yaw = rng.uniform(-np.pi, np.pi)
    grasp = GraspPose(
        [xy[0], xy[1], rng.uniform(0.02, 0.06)], approach, [np.cos(yaw), np.sin(yaw), 0.0], 0.05
    )
    T = np.eye(4)
    T[:3, :3] = grasp.rotation()
    T[:3, 3] = grasp.position_m
    return T


def test_ik_reaches_sampled_workspace_poses_within_2mm_and_2deg():
    config = WorldConfig()
    ik = ArmIK(IKConfig())
    start = ready_arm_qpos(config)
    ik.set_posture(start)
    rng = np.random.default_rng(0)
    n, reached = 100, 0
    for _ in range(n):
        T_target = _sample_workspace_pose(rng, config)
        result, flipped = ik.solve_either_yaw(T_target, start)
        # the reported errors are those of the joint angles returned
        T_reached = ik.T_world_tcp(result.arm_qpos)
        T_goal = flip_about_approach(T_target) if flipped else T_target
        position_error_m, orientation_error_rad = pose_errors(T_goal, T_reached)
        assert position_error_m == pytest.approx(result.position_error_m, abs=1e-9)
        assert orientation_error_rad == pytest.approx(result.orientation_error_rad, abs=1e-7)
        reached += result.within(2e-3, np.deg2rad(2.0))
    assert reached / n >= MIN_REACH_RATE, f"reached {reached}/{n}"


def test_ready_and_clear_poses_point_down_where_configured():
    config = WorldConfig()
    ik = ArmIK()
    for T_goal, q in (
        (T_world_ready_tcp(config), ready_arm_qpos(config)),
        (T_world_clear_tcp(config), clear_arm_qpos(config)),
    ):
        position_error_m, orientation_error_rad = pose_errors(T_goal, ik.T_world_tcp(q))
        assert position_error_m < 1e-4
        # either jaw yaw is fine, so compare the approach axis only
        assert ik.T_world_tcp(q)[:3, 2] @ [0.0, 0.0, -1.0] > np.cos(1e-3)
    np.testing.assert_allclose(
        T_world_ready_tcp(config)[:3, 3], [0.60, 0.25, config.ready_height_m], atol=1e-12
    )


def test_world_and_ik_model_agree_on_the_tcp():
    world = build_arm_world(None)
    world.reset_arm_to_ready()
    ik = ArmIK()
    np.testing.assert_allclose(ik.T_world_tcp(world.arm_qpos()), world.T_world_tcp(), atol=1e-9)


def test_flip_about_approach_keeps_position_and_approach():
    T = T_world_ready_tcp(WorldConfig())
    flipped = flip_about_approach(T)
    np.testing.assert_allclose(flipped[:3, 3], T[:3, 3])
    np.testing.assert_allclose(flipped[:3, 2], T[:3, 2])
    np.testing.assert_allclose(flipped[:3, 0], -T[:3, 0])
    assert np.linalg.det(flipped[:3, :3]) == pytest.approx(1.0)
    assert pose_errors(T, flipped)[1] == pytest.approx(np.pi)


def test_pose_errors_of_a_known_offset():
    T = np.eye(4)
    other = np.eye(4)
    other[:3, 3] = [0.003, 0.004, 0.0]
    angle = np.deg2rad(10.0)
    other[:3, :3] = [
        [np.cos(angle), -np.sin(angle), 0],
        [np.sin(angle), np.cos(angle), 0],
        [0, 0, 1],
    ]
    position_error_m, orientation_error_rad = pose_errors(T, other)
    assert position_error_m == pytest.approx(0.005)
    assert orientation_error_rad == pytest.approx(angle)
