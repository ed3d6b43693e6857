"""Stable poses, checked against the box's own geometry, and the ``pose`` knob simulated."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from simgrasp.analysis.report import read_trials
from simgrasp.bench.runner import run_benchmark, trial_list
from simgrasp.bench.trial import TrialConfig
from simgrasp.objects.resting_poses import closest_resting_pose, other_resting_pose, resting_poses
from simgrasp.policies import make_policy
from simgrasp.sim.perturbation import combined_perturbations
from tests.helpers import box_asset

BOX_M = (0.06, 0.04, 0.025)


def test_a_box_rests_on_each_face_and_each_rest_frame_follows_the_convention(tmp_path):
    box = box_asset(tmp_path, BOX_M)
    poses = resting_poses(box.visual_mesh)
    assert len(poses) == 6 and sum(p.natural for p in poses) == 1
    natural = next(p for p in poses if p.natural)
    assert np.allclose(natural.size_m, BOX_M, atol=1e-6)
    vertices = trimesh.load(str(box.visual_mesh), force="mesh").vertices
    heights = set()
    for pose in poses:
        moved = vertices @ pose.T_rest_object[:3, :3].T + pose.T_rest_object[:3, 3]
        low, high = moved.min(axis=0), moved.max(axis=0)
        assert abs(low[2]) < 1e-9  # on the plane z = 0
        assert np.allclose(0.5 * (low[:2] + high[:2]), 0.0, atol=1e-9)  # footprint centred
        heights.add(round(float(high[2]), 4))
    assert heights == {0.06, 0.04, 0.025}
    # the two largest faces are the likeliest to land on, as a drop would say
    assert sorted(round(p.size_m[2], 4) for p in poses[:2]) == [0.025, 0.025]
    drawn = {other_resting_pose(box.visual_mesh, q).key() for q in np.linspace(0, 0.999, 50)}
    assert len(drawn) == 5  # every pose but the natural one


@pytest.mark.sim
def test_the_pose_knob_rests_the_object_on_another_face_and_labels_it_there(tmp_path):
    box = box_asset(tmp_path, BOX_M, 0.1)
    config = TrialConfig(perturbations=combined_perturbations(["pose"]))
    run_benchmark(
        trial_list([box], 4, 0), "oracle", make_policy("oracle"), tmp_path / "run", config
    )
    rows = read_trials(tmp_path / "run")
    for row in rows:
        up = np.array(row.perturbation["resting_pose_up"])  # object-frame axis pointing up
        quat = row.object_pose["quat_wxyz"]
        R = trimesh.transformations.quaternion_matrix(quat)[:3, :3]
        assert R[2] @ up > np.cos(np.deg2rad(3))  # settled in the drawn pose
        assert up[2] < 0.95 and np.isclose(np.abs(up).max(), 1.0)  # another face of the box
        assert row.n_ground_truth > 0
    assert sum(r.success for r in rows) >= 3


def test_the_closest_stable_pose_is_the_face_the_box_lies_on(tmp_path):
    box = box_asset(tmp_path, BOX_M)
    assert closest_resting_pose(box.visual_mesh, np.eye(3)) is None  # natural
    for pose in resting_poses(box.visual_mesh):
        if pose.natural:
            continue
        # turned about the world's z and tilted 8 degrees: still nearest to this face
        yaw = trimesh.transformations.rotation_matrix(0.7, [0, 0, 1])[:3, :3]
        tilt = trimesh.transformations.rotation_matrix(np.deg2rad(8), [1, 0, 0])[:3, :3]
        R_world_object = tilt @ yaw @ pose.T_rest_object[:3, :3]
        assert closest_resting_pose(box.visual_mesh, R_world_object).key() == pose.key()
