"""GraspPose: frames, the 180-degree flip, transforms and the approach tilt limit."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from simgrasp.grasp.pose import GraspPose

DOWN = np.array([0.0, 0.0, -1.0])


def test_rotation_columns_are_jaw_and_approach():
    grasp = GraspPose([0.1, 0.2, 0.3], [0, 0, -2.0], [1.0, 0.0, 0.5], 0.05)
    R = grasp.rotation()
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_allclose(R[:, 0], [1, 0, 0], atol=1e-12)  # jaw made orthogonal
    np.testing.assert_allclose(R[:, 2], [0, 0, -1], atol=1e-12)


def test_transform_round_trip():
    grasp = GraspPose([0.1, 0.2, 0.3], [0.2, 0.1, -1.0], [1.0, 0.0, 0.0], 0.05)
    T = np.eye(4)
    T[:3, :3] = Rotation.random(random_state=3).as_matrix()
    T[:3, 3] = [0.5, -0.2, 1.0]
    back = grasp.transformed(T).transformed(np.linalg.inv(T))
    for name in ("position_m", "approach", "jaw_axis"):
        np.testing.assert_allclose(getattr(back, name), getattr(grasp, name), atol=1e-12)


def test_tilt_limit_turns_a_steep_approach_to_the_cone_edge():
    tilt = np.deg2rad(60.0)
    grasp = GraspPose([0, 0, 0], [np.sin(tilt), 0.0, -np.cos(tilt)], [0.0, 1.0, 0.0], 0.05)
    limited = grasp.with_tilt_limit(DOWN, np.deg2rad(30.0))
    assert np.degrees(np.arccos(limited.approach @ DOWN)) == pytest.approx(30.0)
    assert limited.approach @ limited.jaw_axis == pytest.approx(0.0, abs=1e-12)
    # A grasp inside the cone is left alone.
    assert limited.with_tilt_limit(DOWN, np.deg2rad(30.0)) is limited


def test_a_pose_with_a_nan_is_not_finite():
    assert GraspPose([0.6, 0.25, 0.05], [0, 0, -1], [1, 0, 0], 0.05).is_finite()
    assert not GraspPose([0.6, np.nan, 0.05], [0, 0, -1], [1, 0, 0], 0.05).is_finite()
    assert not GraspPose([0.6, 0.25, 0.05], [0, 0, -1], [1, 0, 0], np.inf).is_finite()
