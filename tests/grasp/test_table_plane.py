"""The table plane estimated from depth, against the plane the depth was made from."""

from __future__ import annotations

import numpy as np
import pytest

from simgrasp.camera_model import CameraIntrinsics
from simgrasp.grasp.table_plane import TablePlane, estimate_table_plane, fit_table_plane


def _camera_looking_down(tilt_deg: float) -> np.ndarray:
    """``T_robot_camera`` of a camera 0.9 m above the origin, optical axis tilted
    ``tilt_deg`` from straight down about the robot's x axis."""
    a = np.deg2rad(tilt_deg)
    down = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])  # z_cam = -z_robot
    tilt = np.array([[1.0, 0.0, 0.0], [0.0, np.cos(a), -np.sin(a)], [0.0, np.sin(a), np.cos(a)]])
    T = np.eye(4)
    T[:3, :3] = tilt @ down
    T[:3, 3] = [0.0, 0.0, 0.9]
    return T


def _depth_of_plane(T_robot_camera, intrinsics, height_m, noise_m, rng) -> np.ndarray:
    """Exact z-depth of the plane z = ``height_m`` (robot frame) seen by the camera, with
    Gaussian noise; a box-shaped object in the middle of the image stands 5 cm above it."""
    u, v = np.meshgrid(np.arange(intrinsics.width), np.arange(intrinsics.height))
    rays = np.stack(
        [(u - intrinsics.cx) / intrinsics.fx, (v - intrinsics.cy) / intrinsics.fy, np.ones_like(u)],
        axis=-1,
    )  # camera frame, z = 1
    R, t = T_robot_camera[:3, :3], T_robot_camera[:3, 3]
    rays_robot_z = rays @ R[2]
    depth = (height_m - t[2]) / rays_robot_z
    inner = (abs(u - intrinsics.cx) < 40) & (abs(v - intrinsics.cy) < 40)
    depth[inner] = (height_m + 0.05 - t[2]) / rays_robot_z[inner]
    return depth + rng.normal(0.0, noise_m, depth.shape)


@pytest.mark.parametrize(("tilt_deg", "height_m"), [(0.0, 0.0), (30.0, 0.012), (25.0, -0.02)])
def test_the_table_height_below_a_point_is_the_planes(tilt_deg, height_m):
    rng = np.random.default_rng(0)
    intrinsics = CameraIntrinsics(320, 320, 300.0, 300.0, 160.0, 160.0)
    T = _camera_looking_down(tilt_deg)
    depth = _depth_of_plane(T, intrinsics, height_m, 0.0015, rng)
    plane = estimate_table_plane(depth, intrinsics, T, rng)
    assert plane is not None and plane.normal[2] > 0.999
    assert plane.height_below_m(np.array([0.05, -0.03, 0.1])) == pytest.approx(height_m, abs=5e-4)


def test_too_little_depth_gives_no_plane():
    intrinsics = CameraIntrinsics(320, 320, 300.0, 300.0, 160.0, 160.0)
    depth = np.full((320, 320), np.nan)
    depth[:5, :5] = 0.9
    rng = np.random.default_rng(0)
    assert estimate_table_plane(depth, intrinsics, np.eye(4), rng) is None


def test_the_fitted_normal_faces_the_camera():
    rng = np.random.default_rng(1)
    points = np.column_stack(
        [rng.uniform(-0.2, 0.2, 500), rng.uniform(-0.2, 0.2, 500), np.full(500, 0.8)]
    )
    normal, offset = fit_table_plane(points, rng)
    np.testing.assert_allclose(normal, [0.0, 0.0, -1.0], atol=1e-9)
    assert offset == pytest.approx(-0.8)


def test_height_above_is_the_signed_distance_to_a_tilted_plane():
    normal = np.array([0.1, -0.2, 1.0])  # not unit: the distance divides by its length
    plane = TablePlane(normal, 0.3)
    foot = normal * 0.3 / (normal @ normal)  # the plane's point nearest the origin
    unit = normal / np.linalg.norm(normal)
    points = np.stack([foot + 0.05 * unit, foot - 0.02 * unit, foot + np.cross(unit, [1, 0, 0])])
    np.testing.assert_allclose(plane.height_above_m(points), [0.05, -0.02, 0.0], atol=1e-12)
