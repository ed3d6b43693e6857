"""The head camera against known scene geometry: the table plane and a box of known size."""

from __future__ import annotations

import numpy as np
import pytest

from simgrasp.camera_model import CameraIntrinsics, point_cloud, surface_normals
from simgrasp.control import build_arm_world
from simgrasp.sim.camera import RGBDCamera
from simgrasp.sim.robot import HEAD_CAMERA

pytestmark = pytest.mark.sim  # every test here drives MuJoCo


@pytest.fixture(scope="module")
def empty_frame():
    world = build_arm_world(None)
    size = world.config.image_size_px
    with RGBDCamera(world.model, HEAD_CAMERA, size, size) as camera:
        frame = camera.capture(world.data)
    return world, frame


def _world_points(frame) -> np.ndarray:
    points = point_cloud(frame.depth_m, frame.intrinsics).reshape(-1, 3)
    T = frame.T_world_camera
    return points @ T[:3, :3].T + T[:3, 3]


def test_intrinsics_from_fovy_round_trip():
    intrinsics = CameraIntrinsics.from_fovy(320, 320, 20.0)
    # f = 160 / tan(10 deg)
    assert intrinsics.fy == pytest.approx(160.0 / np.tan(np.deg2rad(10.0)))
    rng = np.random.default_rng(0)
    pixels = rng.uniform(0, 319, (50, 2))
    depth = rng.uniform(0.5, 1.5, 50)
    back = intrinsics.project(intrinsics.deproject(pixels, depth))
    np.testing.assert_allclose(back, pixels, atol=1e-9)


def test_depth_deprojects_to_table_height(empty_frame):
    world, frame = empty_frame
    table = world.model.geom("table_top").id
    on_table = (frame.geom_ids == table).reshape(-1) & np.isfinite(frame.depth_m).reshape(-1)
    assert on_table.mean() > 0.9  # the camera looks at the table
    heights = _world_points(frame)[on_table, 2]
    assert np.max(np.abs(heights - world.table_height_m)) < 0.002


def test_table_normals_point_up(empty_frame):
    world, frame = empty_frame
    table = world.model.geom("table_top").id
    normals = surface_normals(point_cloud(frame.depth_m, frame.intrinsics)).reshape(-1, 3)
    keep = (frame.geom_ids == table).reshape(-1) & np.all(np.isfinite(normals), axis=1)
    normals_world = normals[keep] @ frame.T_world_camera[:3, :3].T
    angles = np.degrees(np.arccos(np.clip(normals_world[:, 2], -1.0, 1.0)))
    assert np.percentile(angles, 99) < 2.0


def test_camera_depression_and_scale(empty_frame):
    """60 degrees down, and a 10 cm object at the workspace centre spans 80-120 px."""
    world, frame = empty_frame
    optical_axis = frame.T_world_camera[:3, 2]
    assert np.degrees(np.arcsin(-optical_axis[2])) == pytest.approx(60.0, abs=1e-6)
    centre = world.config.workspace_center_world_m(world.table_height_m)
    distance = np.linalg.norm(centre - frame.T_world_camera[:3, 3])
    span_px = 0.10 * frame.intrinsics.fx / distance
    assert 80 <= span_px <= 120


def test_box_top_deprojects_to_its_height(box):
    world = build_arm_world(box)
    world.set_object_pose(np.array([0.6, 0.25, world.table_height_m]), np.array([1.0, 0, 0, 0]))
    size = world.config.image_size_px
    with RGBDCamera(world.model, HEAD_CAMERA, size, size) as camera:
        frame = camera.capture(world.data)
    on_box = np.isin(frame.geom_ids, list(world.object_geom_ids)).reshape(-1)
    points = _world_points(frame)[on_box]
    # Pixels whose rays land inside the top face's inner square (sides seen at 60 degrees
    # land outside it): their heights must be the box's.
    inner = np.all(np.abs(points[:, :2] - [0.6, 0.25]) < 0.02, axis=1)
    top = points[inner]
    assert len(top) > 100
    assert np.max(np.abs(top[:, 2] - (world.table_height_m + 0.05))) < 0.002
