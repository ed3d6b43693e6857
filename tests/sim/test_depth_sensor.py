"""Depth-sensor models: exact depth, and a Kinect-like one that fails where the paper's did."""

from __future__ import annotations

import numpy as np
import pytest

from simgrasp.bench.protocol import get_protocol
from simgrasp.bench.trial import ObjectSession, TrialConfig, run_trial, trial_seed
from simgrasp.errors import UserError
from simgrasp.grasp.outcome import Failure
from simgrasp.objects import load_library
from simgrasp.policies import make_policy
from simgrasp.sim.calibration import run_calibration
from simgrasp.sim.depth_sensor import DepthInput, get_depth_sensor


def _plane(depth_m: float, normal=(0.0, 0.0, -1.0), shape=(60, 60)) -> DepthInput:
    depth = np.full(shape, depth_m, dtype=np.float32)
    points = np.zeros(shape + (3,))
    points[..., 2] = depth_m
    normals = np.broadcast_to(np.asarray(normal, dtype=np.float64), shape + (3,)).copy()
    return DepthInput(depth, normals, points, np.zeros(shape, dtype=bool))


def test_ideal_is_exact():
    frame = _plane(0.9)
    out = get_depth_sensor("ideal")(frame, np.random.default_rng(0))
    np.testing.assert_array_equal(out, frame.depth_m)


def test_kinect_noise_grows_with_distance_and_fails_at_grazing_angles():
    kinect = get_depth_sensor("kinect")
    near = kinect(_plane(0.6), np.random.default_rng(0))
    far = kinect(_plane(1.4), np.random.default_rng(0))
    assert np.nanstd(far) > 2 * np.nanstd(near) > 0
    grazing = np.array([np.sin(np.deg2rad(85.0)), 0.0, -np.cos(np.deg2rad(85.0))])
    assert np.all(np.isnan(kinect(_plane(1.0, grazing), np.random.default_rng(0))))


def test_unknown_sensor_lists_the_valid_ones():
    with pytest.raises(UserError, match="ideal.*kinect"):
        get_depth_sensor("lidar")


@pytest.mark.parametrize("policy_name", ["oracle", "pca"])
@pytest.mark.sim
def test_glass_has_no_kinect_depth_and_only_its_outline_can_be_grasped(policy_name):
    config = TrialConfig(protocol=get_protocol("paper"))  # Kinect-like depth
    session = ObjectSession(load_library().get("glass"), config)
    calibration = run_calibration(config.world)
    policy = make_policy(policy_name)
    rows = [
        run_trial(session, i, trial_seed(0, "glass", i), policy_name, policy, calibration, config)
        for i in range(3)
    ]
    session.close()
    # The oracle's rectangles lie on the glass's depth hole and are read at the top its outline
    # gives (simgrasp.grasp.silhouette): they verify and hold. pca segments the depth, in which
    # the glass is not: it finds no object, or grasps a blob of the table's noise and closes on
    # nothing: never a success, never an error row.
    if policy_name == "oracle":
        assert all(row.success for row in rows)
        # Straight down the sensed table's normal.
        assert all(row.grasp_pose_robot["approach"][2] < -0.999 for row in rows)
    else:
        assert {row.failure for row in rows} <= {Failure.NO_CANDIDATE, Failure.EMPTY_GRASP}
    assert all(row.n_ground_truth > 0 for row in rows)
