"""Ground-truth grasps of a view, against the known geometry of a box."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from simgrasp.control import build_arm_world
from simgrasp.groundtruth.grasp_labels import (
    LabelConfig,
    chord_rectangles,
    ground_truth_grasps,
    object_grasp_candidates,
)
from simgrasp.sim.camera import RGBDCamera
from simgrasp.sim.robot import HEAD_CAMERA
from tests.helpers import box_asset

pytestmark = pytest.mark.sim  # every test here drives MuJoCo


def test_box_grasps_span_its_sides_along_its_axes(tmp_path):
    asset = box_asset(tmp_path, size_m=(0.05, 0.07, 0.04))
    world = build_arm_world(asset)
    yaw = np.deg2rad(30.0)
    world.set_object_pose(
        np.array([0.6, 0.25, 0.0]), np.array([np.cos(yaw / 2), 0, 0, np.sin(yaw / 2)])
    )
    with RGBDCamera(world.model, HEAD_CAMERA, 320, 320) as camera:
        frame = camera.capture(world.data)
    mesh = trimesh.load(asset.visual_mesh, force="mesh")
    antipodal_only = LabelConfig(n_plate_lines=0)
    candidates = object_grasp_candidates(mesh, np.random.default_rng(0), antipodal_only)
    grasps = ground_truth_grasps(candidates, world.T_world_object(), 0.0, frame, antipodal_only)
    assert len(grasps) > 20
    # Antipodal widths are the box's sides; jaws lie along its (yawed) x or y axis.
    assert np.all(
        np.isclose(grasps.width_m, 0.05, atol=1e-6) | np.isclose(grasps.width_m, 0.07, atol=1e-6)
    )
    box_x = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    along_x = np.abs(grasps.jaw_axis @ box_x)
    assert np.all((along_x > np.cos(np.deg2rad(1.0))) | (along_x < np.sin(np.deg2rad(1.0))))
    # The top point is the box's top face; the rectangles lie on the box in the image.
    np.testing.assert_allclose(grasps.top_m[:, 2], 0.04, atol=1e-6)
    on_box = np.isin(frame.geom_ids, list(world.object_geom_ids))
    centres = np.round(grasps.rects[:, :2]).astype(int)
    assert on_box[centres[:, 1], centres[:, 0]].all()
    # The plates add slanted grasps: no wider than the jaws, centred on the box in the image
    # too, and (but for a rare corner pinched at a slant the friction rule lets through) no
    # narrower than the box's short side less the grid.
    with_plates = ground_truth_grasps(
        object_grasp_candidates(mesh, np.random.default_rng(0)), world.T_world_object(), 0.0, frame
    )
    plates = with_plates.width_m[len(grasps) :]
    assert len(plates) > 100
    assert np.all(plates <= LabelConfig().max_width_m)
    assert np.mean(plates >= 0.05 - 0.002) > 0.99
    centres = np.round(with_plates.rects[:, :2]).astype(int)
    assert on_box[centres[:, 1], centres[:, 0]].mean() > 0.99


def test_object_without_any_antipodal_pair_has_no_labels_not_an_error():
    """Regression: the ray helper raised IndexError when no pair existed (too wide a box)."""
    mesh = trimesh.creation.box(extents=(0.2, 0.2, 0.2))
    mesh.apply_translation([0.0, 0.0, 0.1])
    candidates = object_grasp_candidates(
        mesh, np.random.default_rng(0), LabelConfig(n_plate_lines=0)
    )
    assert len(candidates.width_m) == 0 and candidates.clear.shape == (0,)


def test_chord_rectangles_span_the_silhouette_along_their_angle():
    mask = np.zeros((120, 160), dtype=bool)
    mask[40:80, 30:130] = True  # 100 px wide, 40 px tall
    rects = chord_rectangles(mask, np.random.default_rng(0), 40, plate_px=12.0)
    assert len(rects) > 30 and np.all(rects[:, 3] == 12.0)
    for x, y, w, _, theta in rects:
        # independent: the line through the centre at theta, clipped to the box
        t = np.deg2rad(theta)
        direction = np.array([np.cos(t), -np.sin(t)])
        along = []
        for s in np.linspace(-200, 200, 40001):
            px, py = x + s * direction[0], y + s * direction[1]
            if 29.5 <= px < 129.5 and 39.5 <= py < 79.5:
                along.append(s)
        assert abs((max(along) - min(along)) - w) < 2.5  # pixel rounding at both ends
        assert abs(max(along) + min(along)) < 2.5  # centred on the chord
    assert chord_rectangles(np.zeros((10, 10), bool), np.random.default_rng(0), 5, 3.0).shape == (
        0,
        5,
    )
