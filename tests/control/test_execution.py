"""Grasp execution in the real simulation: success, slip, determinism, failure reasons."""

from __future__ import annotations

import numpy as np
import pytest

from simgrasp.control import (
    PHASES,
    ExecutionConfig,
    build_arm_world,
    execute_grasp,
    usable_grasp_depth_m,
)
from simgrasp.control.ik import ArmIK, IKConfig
from simgrasp.grasp.outcome import Failure
from simgrasp.grasp.pose import GraspPose
from simgrasp.sim.world import World
from tests.helpers import box_asset as write_box_asset

pytestmark = pytest.mark.sim  # every test here drives MuJoCo


def _T(position, rotation) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = rotation
    T[:3, 3] = position
    return T


#: The box of conftest.py [m].
BOX_SIZE_M = (0.05, 0.05, 0.05)


def test_top_down_grasp_of_a_box_succeeds(box_world: World, top_down_grasp):
    box_world.reset()
    box_world.spawn_object(np.random.default_rng(0))
    result = execute_grasp(box_world, top_down_grasp(box_world), box_world.table_height_m)
    assert result.success, result.detail
    assert result.failure is None
    assert result.lift_m == pytest.approx(ExecutionConfig().lift_m, abs=0.02)
    assert set(result.phase_timings_s) == set(PHASES)
    assert all(box_world.object_touches_pads())
    assert result.ik_position_error_m["grasp"] < 2e-3


def _pose_in_tcp(world: World) -> np.ndarray:
    return np.linalg.inv(world.T_world_tcp()) @ world.T_world_object()


def test_slip_of_a_200g_box_lifted_15cm_and_held_2s_is_below_5mm(box_world: World, top_down_grasp):
    box_world.reset()
    box_world.spawn_object(np.random.default_rng(1))
    assert box_world.model.body("object").mass[0] == pytest.approx(0.2)
    after_close: list[np.ndarray] = []

    def recorder(world: World, phase: str) -> None:
        if phase == "close":
            after_close[:] = [_pose_in_tcp(world)]  # keeps the last tick of the closing

    config = ExecutionConfig(lift_m=0.15, hold_s=2.0)
    result = execute_grasp(
        box_world, top_down_grasp(box_world), box_world.table_height_m, config, recorder
    )
    assert result.success, result.detail
    slip_m = float(np.linalg.norm(_pose_in_tcp(box_world)[:3, 3] - after_close[0][:3, 3]))
    assert slip_m < 0.005, f"slipped {slip_m * 1e3:.2f} mm"


def test_same_seed_gives_the_same_spawn_and_outcome(box_asset, top_down_grasp):
    outcomes = []
    for _ in range(2):
        world = build_arm_world(box_asset)
        pose = world.spawn_object(np.random.default_rng(3))
        result = execute_grasp(world, top_down_grasp(world), world.table_height_m)
        outcomes.append((pose, result, world.data.qpos.copy()))
    (pose_a, result_a, qpos_a), (pose_b, result_b, qpos_b) = outcomes
    np.testing.assert_array_equal(pose_a[0], pose_b[0])
    np.testing.assert_array_equal(pose_a[1], pose_b[1])
    np.testing.assert_array_equal(qpos_a, qpos_b)
    a, b = result_a.as_dict(), result_b.as_dict()
    a.pop("phase_timings_s")
    b.pop("phase_timings_s")
    assert a == b


def test_a_grasp_out_of_reach_is_unreachable(box_world: World):
    box_world.reset()
    box_world.spawn_object(np.random.default_rng(2))
    far = GraspPose([1.4, 0.25, 0.05], [0, 0, -1], [1, 0, 0], 0.06)
    result = execute_grasp(box_world, far, box_world.table_height_m)
    assert result.failure is Failure.UNREACHABLE
    assert result.ik_position_error_m["grasp"] > ExecutionConfig().position_tolerance_m


def test_a_pregrasp_the_solve_from_ready_misses_is_solved_from_the_grasp(box_world: World):
    # pca's grasp of the apple in results/power/all50/pca (trial 14): its pregrasp, solved from
    # the ready pose, ended 160 mm off (a local solver's dead end) and the trial was recorded
    # `unreachable`; solved again from the grasp's own solution, 10 cm away, it is reached.
    position, approach = [0.696862, 0.158961, 0.056917], [-0.068723, 0.230615, -0.970615]
    grasp = GraspPose(position, approach, [0.958353, 0.285587, 0.0], 0.086926)
    config = ExecutionConfig()
    # The pregrasp the trial planned: the jaw yawed by 180 degrees (the IK's choice), the TCP
    # grasp_depth_m in along the approach, then standoff_m back.
    flipped = grasp.flipped()
    T_pregrasp = np.eye(4)
    T_pregrasp[:3, :3] = flipped.rotation()
    back_m = config.grasp_depth_m - config.standoff_m
    T_pregrasp[:3, 3] = flipped.position_m + back_m * flipped.approach
    ik = ArmIK(IKConfig())
    ik.set_posture(box_world.rest_poses.ready_qpos)
    assert ik.solve(T_pregrasp, box_world.rest_poses.ready_qpos).position_error_m > 0.1
    box_world.reset()
    box_world.spawn_object(np.random.default_rng(2))  # a box away from the grasp
    result = execute_grasp(box_world, grasp, box_world.table_height_m)
    assert result.failure is not Failure.UNREACHABLE, result.detail
    assert result.ik_position_error_m["pregrasp"] < config.position_tolerance_m


def test_closing_beside_the_box_is_an_empty_grasp(box_world: World):
    box_world.reset()
    box_world.set_object_pose(np.array([0.54, 0.19, 0.0]), np.array([1.0, 0.0, 0.0, 0.0]))
    box_world.settle()
    # 17 cm from the box, still inside the workspace
    result = execute_grasp(
        box_world,
        GraspPose([0.66, 0.31, 0.05], [0, 0, -1], [1, 0, 0], 0.06),
        box_world.table_height_m,
    )
    assert result.failure is Failure.EMPTY_GRASP, result.detail


def test_pushing_the_box_sideways_is_a_collision(box_world: World):
    box_world.reset()
    box_world.set_object_pose(np.array([0.60, 0.25, 0.0]), np.array([1.0, 0.0, 0.0, 0.0]))
    box_world.settle()
    # approach horizontally (+x) onto the box's -x face with the jaw nearly closed
    face = np.array([0.60 - BOX_SIZE_M[0] / 2, 0.25, 0.035])
    result = execute_grasp(
        box_world, GraspPose(face, [1, 0, 0], [0, 1, 0], 0.02), box_world.table_height_m
    )
    assert result.failure is Failure.COLLISION, result.detail


def test_grasp_depth_keeps_the_fingertips_above_the_table(box_world: World):
    config = ExecutionConfig(grasp_depth_m=0.02, fingertip_clearance_m=0.006)  # explicit
    down = np.diag([1.0, -1.0, -1.0])  # approach (z) straight down
    # high grasp point: the full configured depth
    assert (
        usable_grasp_depth_m(box_world.table_height_m, _T([0.6, 0.25, 0.10], down), 0.05, config)
        == 0.02
    )
    # a point 1 cm above the table: fingertips (2 cm beyond the TCP) at most at 6 mm, so the
    # TCP stops 0.01 - 0.02 - 0.006 = -0.016 m short of the point
    depth_m = usable_grasp_depth_m(
        box_world.table_height_m, _T([0.6, 0.25, 0.01], down), 0.05, config
    )
    assert depth_m == pytest.approx(-0.016)


def test_fingers_that_come_down_on_the_box_are_landed_on_top_not_slipped(tmp_path):
    # An 8 x 5 x 3 cm box grasped across its 8 cm side with the jaw opened to 3 cm: the
    # fingertips land on its top face, touch it from above, and lift nothing.
    world = build_arm_world(write_box_asset(tmp_path, (0.08, 0.05, 0.03), 0.2))
    world.reset()
    world.set_object_pose(np.array([0.60, 0.25, 0.0]), np.array([1.0, 0.0, 0.0, 0.0]))
    world.settle()
    position, _ = world.object_pose()
    grasp = GraspPose(position + [0.0, 0.0, 0.03], [0, 0, -1], [1, 0, 0], 0.03)
    result = execute_grasp(world, grasp, world.table_height_m)
    assert result.failure is Failure.LANDED_ON_TOP, result.detail
    assert result.lift_m < 0.01


def test_a_grasp_that_drags_the_object_across_the_table_fails_as_dragged(
    box_world: World, top_down_grasp
):
    box_world.reset()
    box_world.spawn_object(np.random.default_rng(4))
    centred = top_down_grasp(box_world, opening_m=0.10)
    result = execute_grasp(box_world, centred, box_world.table_height_m)
    assert result.success, result.detail
    assert result.drag_m < ExecutionConfig().drag_tolerance_m

    # 2 cm off centre along the jaw: the near pad meets its face 3 cm before the far one
    # and shoves the box about 2 cm before both touch
    box_world.reset()
    box_world.spawn_object(np.random.default_rng(4))
    grasp = top_down_grasp(box_world, opening_m=0.10)
    shifted = GraspPose(
        grasp.position_m + 0.02 * grasp.jaw_axis, grasp.approach, grasp.jaw_axis, grasp.opening_m
    )
    result = execute_grasp(box_world, shifted, box_world.table_height_m)
    assert result.failure is Failure.DRAGGED, result.detail
    assert 0.015 < result.drag_m < 0.025
