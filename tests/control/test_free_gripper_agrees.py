"""The labeller's free gripper judges a grasp as the arm does: the same rim grasp on the
benchmark's bowl (0.36 kg, held 7 cm off its centre of mass) is executed by both, from the
same rest pose, at the same friction, and both hold it.

The pose and grasp are those of an ``oracle`` trial under ``paper`` (bowl, trial 0): the arm
held it. The bowl slides about 3 cm down the pads as it is lifted and then holds; a free
gripper that lifted 10 cm and asked for 8 (before the lift and judgement were shared)
called it ``slipped``, and so labelled every such rim grasp of a bowl negative.
"""

from __future__ import annotations

import numpy as np
import pytest

from simgrasp.control import ExecutionConfig, build_arm_world, execute_grasp
from simgrasp.control.free_gripper import FreeGripperWorld
from simgrasp.grasp.pose import GraspPose
from simgrasp.objects.library import load_library
from simgrasp.sim.world import set_object_friction

pytestmark = pytest.mark.sim

BOWL_POSITION_M = np.array([0.575671, 0.282429, -5e-06])
BOWL_QUAT_WXYZ = np.array([0.042746, 0.0, 0.0, 0.999086])
FRICTION = 0.406374
RIM_GRASP = GraspPose(
    np.array([0.513926, 0.245659, 0.060189]),
    np.array([-0.15429, 0.207803, -0.965926]),
    np.array([-0.802888, -0.596129, 0.0]),
    0.024708,
)


@pytest.fixture(scope="module")
def bowl():
    return load_library().get("bowl")


def test_the_arm_and_the_free_gripper_both_hold_the_rim_grasp(bowl):
    world = build_arm_world(bowl)
    world.set_object_friction(FRICTION)
    world.set_object_pose(BOWL_POSITION_M, BOWL_QUAT_WXYZ)
    arm = execute_grasp(world, RIM_GRASP, world.table_height_m)
    free_world = FreeGripperWorld(bowl)
    set_object_friction(free_world.model, FRICTION)
    free = free_world.try_grasp(BOWL_POSITION_M, BOWL_QUAT_WXYZ, RIM_GRASP)
    assert arm.success, arm.detail
    assert free.success, free
    lift = ExecutionConfig()
    # it slid in the pads (the hand rose lift_m), more than the old 2 cm margin allowed
    assert lift.success_lift_m <= free.lift_m < lift.lift_m - 0.02
    assert free.lift_m == pytest.approx(arm.lift_m, abs=0.02)
