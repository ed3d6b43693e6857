"""The 4-point calibration recovers the true camera pose from the rendered image alone."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from simgrasp.control import build_arm_world
from simgrasp.sim.calibration import fit_rigid_transform, run_calibration, workspace_error_m
from simgrasp.sim.camera import camera_pose_world
from simgrasp.sim.robot import HEAD_CAMERA

pytestmark = pytest.mark.sim  # every test here drives MuJoCo


def test_kabsch_recovers_a_random_rigid_transform():
    rng = np.random.default_rng(0)
    T = np.eye(4)
    T[:3, :3] = Rotation.random(random_state=1).as_matrix()
    T[:3, 3] = rng.normal(size=3)
    points = rng.normal(size=(4, 3))
    moved = points @ T[:3, :3].T + T[:3, 3]
    np.testing.assert_allclose(fit_rigid_transform(points, moved), T, atol=1e-12)


def test_calibration_recovers_true_transform_within_2mm():
    calibration = run_calibration()
    world = build_arm_world(None)
    T_true = camera_pose_world(world.model, world.data, HEAD_CAMERA)
    assert calibration.residual_m < 0.002
    # Every point of the workspace volume maps to within 2 mm of where it truly is.
    rng = np.random.default_rng(0)
    centre = world.config.workspace_center_world_m(world.table_height_m)
    points_world = centre + rng.uniform([-0.15, -0.15, 0.0], [0.15, 0.15, 0.15], (200, 3))
    T_inv = np.linalg.inv(T_true)
    points_camera = points_world @ T_inv[:3, :3].T + T_inv[:3, 3]
    error = np.linalg.norm(calibration.to_robot(points_camera) - points_world, axis=1)
    assert error.max() < 0.002


def test_markers_seen_through_the_kinect_give_a_larger_error_in_a_stated_band():
    exact = run_calibration()
    sensed = [run_calibration(sensor="kinect", rng=np.random.default_rng(s)) for s in range(4)]
    errors_mm = np.array([1000 * c.error_m for c in sensed])
    # the error is measured against the true camera pose; the sensor's noise gives 0.3-3 mm
    assert np.all((errors_mm > 0.3) & (errors_mm < 3.0)), errors_mm
    assert errors_mm.mean() > 1000 * exact.error_m
    assert all(c.sensor == "kinect" for c in sensed) and exact.sensor is None
    # different noise, different estimates: the error is not a constant
    assert np.ptp(errors_mm) > 0.05


def test_the_workspace_error_of_the_true_pose_is_zero_and_of_a_shift_is_the_shift():
    world = build_arm_world(None)
    T_true = camera_pose_world(world.model, world.data, HEAD_CAMERA)
    assert workspace_error_m(T_true, T_true, world.config) == pytest.approx(0.0, abs=1e-12)
    shifted = T_true.copy()
    shifted[:3, 3] += [0.003, 0.0, -0.004]  # 5 mm, the same for every point
    assert workspace_error_m(shifted, T_true, world.config) == pytest.approx(0.005, rel=1e-9)
