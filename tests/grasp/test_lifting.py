"""Rectangle -> 3D grasp, checked against the known geometry of a rendered box."""

from __future__ import annotations

import numpy as np
import pytest

from simgrasp.camera_model import CameraIntrinsics
from simgrasp.control import build_arm_world
from simgrasp.grasp.lifting import (
    DepthSurface,
    GraspPointConfig,
    NoDepthError,
    grasp_from_rectangle,
    grasp_on_surface,
)
from simgrasp.grasp.rectangle import jaw_axis, rectangles_from_corners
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


def test_one_surface_lifts_many_rectangles_as_each_alone(box_view):
    # The oracle and a relabelling lift many rectangles of one view on one DepthSurface: each
    # must get the grasp a fresh lift of its own gives, whatever was lifted before it.
    _, frame = box_view
    across = _rectangle_across_box_top(frame)
    rects = [across + [dx, dy, 0.0, 0.0, dtheta] for dx, dy, dtheta in
             [(0, 0, 0), (4, -3, 20), (-6, 5, -35), (0, 0, 90), (2, 2, 0)]]  # fmt: skip
    surface = DepthSurface.of(frame.depth_m, frame.intrinsics)
    for rect in [*rects, *rects[::-1]]:
        shared = grasp_on_surface(rect, surface)
        alone = grasp_from_rectangle(rect, frame.depth_m, frame.intrinsics)
        assert shared.as_dict() == alone.as_dict()


@pytest.mark.parametrize("theta_deg", [0.0, 30.0, 60.0, 90.0, -45.0])
def test_on_a_steep_face_the_jaw_is_the_rectangles(theta_deg):
    # A camera looking straight down (up = -z in its frame) at a plane tilted 72 degrees
    # about the camera's y axis (a cup's wall seen from above): the surface normal is near
    # horizontal. The jaw must be the rectangle's image direction, level, whatever its angle
    # (it used to be made orthogonal to the normal, which turned every jaw along the wall),
    # and the approach orthogonal to it.
    intrinsics = CameraIntrinsics(120, 120, 300.0, 300.0, 59.5, 59.5)
    tilt = np.deg2rad(72.0)
    normal = np.array([np.sin(tilt), 0.0, -np.cos(tilt)])  # facing the camera
    u, v = np.meshgrid(np.arange(120.0), np.arange(120.0))
    rays = np.stack([(u - 59.5) / 300.0, (v - 59.5) / 300.0, np.ones_like(u)], axis=-1)
    depth = (normal @ np.array([0.0, 0.0, 0.5])) / (rays @ normal)  # the plane through z=0.5
    up = np.array([0.0, 0.0, -1.0])
    rect = np.array([59.5, 59.5, 40.0, 12.0, theta_deg])
    grasp = grasp_from_rectangle(rect, depth.astype(np.float32), intrinsics, up_camera=up)
    image_jaw = np.append(jaw_axis(theta_deg), 0.0)  # a top-down camera: image = camera x, y
    assert abs(grasp.jaw_axis @ image_jaw) > np.cos(np.deg2rad(1.0))
    assert abs(grasp.jaw_axis @ up) < 1e-9
    assert abs(grasp.approach @ grasp.jaw_axis) < 1e-9
    assert np.linalg.norm(grasp.approach) == pytest.approx(1.0)
    assert grasp.approach @ -normal > 0.3  # into the surface
