"""A box object for the control tests (no dependence on the generated object library)."""

from __future__ import annotations

import numpy as np
import pytest

from simgrasp.control import build_arm_world
from simgrasp.grasp.pose import GraspPose
from simgrasp.objects.asset import ObjectAsset
from simgrasp.sim.world import World
from tests.helpers import box_asset as write_box_asset

BOX_SIZE_M = (0.05, 0.05, 0.05)
BOX_MASS_KG = 0.2


def top_down_box_grasp(world: World, opening_m: float = 0.08) -> GraspPose:
    """By hand: the centre of the settled box's top face, approach straight down, the jaw
    across the box's x faces (the box frame's x axis, given by the object's yaw)."""
    position, quat = world.object_pose()
    yaw = 2.0 * np.arctan2(quat[3], quat[0])
    top = position + np.array([0.0, 0.0, BOX_SIZE_M[2]])
    return GraspPose(top, [0.0, 0.0, -1.0], [np.cos(yaw), np.sin(yaw), 0.0], opening_m)


@pytest.fixture(scope="module")
def box_asset(tmp_path_factory) -> ObjectAsset:
    """A 5 cm, 200 g box."""
    return write_box_asset(tmp_path_factory.mktemp("box"), BOX_SIZE_M, BOX_MASS_KG)


@pytest.fixture(scope="module")
def box_world(box_asset) -> World:
    return build_arm_world(box_asset)


@pytest.fixture()
def top_down_grasp():
    """:func:`top_down_box_grasp`, for tests (conftest modules are not importable)."""
    return top_down_box_grasp
