"""Rectangle -> 3D grasp, checked against the known geometry of a rendered box."""

from __future__ import annotations

import numpy as np
import pytest

from simgrasp.control import build_arm_world
from simgrasp.grasp.lifting import GraspPointConfig, NoDepthError, grasp_from_rectangle
from simgrasp.grasp.rectangle import rectangles_from_corners
from simgrasp.sim.camera import RGBDCamera
from simgrasp.sim.robot import HEAD_CAMERA

pytestmark = pytest.mark.sim  # every test here drives MuJoCo


@pytest.fixture(scope="module")
def box_view(tmp_path_factory):
    from tests.helpers import box_asset

    world = build_arm_world(box_asset(tmp_path_factory.mktemp("box")))
    world.set_object_pose(np.array([0.6, 0.25, world.table_height_m]), np.array([1.0, 0, 0, 0]))
    size = world.config.image_size_px
    with RGBDCamera(world.model, HEAD_CAMERA, size, size) as camera:
        frame = camera.capture(world.data)
    return world, frame


def _rectangle_across_box_top(frame) -> np.ndarray:
    """The image rectangle of the box top's band across x (jaw along world x)."""
    corners_world = np.array(
        [[0.575, 0.24, 0.05], [0.625, 0.24, 0.05], [0.625, 0.26, 0.05], [0.575, 0.26, 0.05]]
    )
    T_inv = np.linalg.inv(frame.T_world_camera)
    corners_camera = corners_world @ T_inv[:3, :3].T + T_inv[:3, 3]
    return rectangles_from_corners(frame.intrinsics.project(corners_camera)[None])[0]


def test_grasp_on_box_top(box_view):
    world, frame = box_view
    config = GraspPointConfig()
    grasp = grasp_from_rectangle(_rectangle_across_box_top(frame), frame.depth_m, frame.intrinsics)
    grasp_world = grasp.transformed(frame.T_world_camera)
    # On the top face (z = 5 cm), at the near edge of the band (minimum depth).
    assert grasp_world.position_m[2] == pytest.approx(0.05, abs=0.002)
    assert abs(grasp_world.position_m[1] - 0.25) < 0.01 + 0.005  # band half-width + 4 px
    # Centred between the jaws along x.
    assert grasp_world.position_m[0] == pytest.approx(0.60, abs=0.003)
    # Approach straight down, jaws along world x.
    assert np.degrees(np.arccos(-grasp_world.approach[2])) < 2.0
    assert abs(grasp_world.jaw_axis[0]) > np.cos(np.deg2rad(3.0))
    # Opening: the 5 cm band, foreshortening ignored (< 1 cm at this view), plus the margin.
    assert grasp.opening_m == pytest.approx(0.05 + config.opening_margin_m, abs=0.01)


def test_rectangle_without_depth_is_reported(box_view):
    _, frame = box_view
    depth = np.full_like(frame.depth_m, np.nan)
    with pytest.raises(NoDepthError):
        grasp_from_rectangle(_rectangle_across_box_top(frame), depth, frame.intrinsics)
