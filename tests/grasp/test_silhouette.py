"""Measuring an object the depth sensor cannot see from its depth hole, on real renders."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
import trimesh

from simgrasp.control.arm_scene import ArmScene
from simgrasp.grasp.lifting import DepthSurface, grasp_over_hole, rectangle_mask
from simgrasp.grasp.silhouette import hole_under, measure_hole_object
from simgrasp.grasp.table_plane import TablePlane
from simgrasp.objects import load_library
from simgrasp.objects.asset import ObjectAsset
from simgrasp.sim.depth_sensor import sense
from simgrasp.sim.world import WorldConfig


def transparent_cylinder(folder: Path, diameter_m: float, height_m: float) -> ObjectAsset:
    """A glass cylinder standing on its base (a bottle, a jar) as a benchmark asset."""
    mesh = trimesh.creation.cylinder(radius=diameter_m / 2, height=height_m, sections=48)
    mesh.apply_translation([0.0, 0.0, height_m / 2])
    path = folder / f"cylinder_{diameter_m}_{height_m}.obj"
    mesh.export(path)
    return ObjectAsset(
        name=path.stem,
        category="containers",
        split="unseen",
        mass_kg=0.2,
        material="glass",
        visual_mesh=path,
        collision_meshes=(path,),
        size_m=(diameter_m, diameter_m, height_m),
        rgba=(0.85, 0.92, 0.95, 0.3),
        transparent=True,
    )


@dataclass(frozen=True)
class SensedView:
    """A settled view under the Kinect-like sensor, and the truth from the object's mesh in
    its settled pose (the robot frame is the world frame here)."""

    surface: DepthSurface
    T_robot_camera: np.ndarray
    table: TablePlane
    top_m: float  # the object's top above the table
    width_m: float  # its extent along world x
    centre_px: np.ndarray  # the pixel of its vertices' mean


def sensed_views(asset: ObjectAsset, n: int) -> Iterator[SensedView]:
    """``n`` settled views of ``asset`` (seeds 0 .. n - 1)."""
    scene = ArmScene(asset, WorldConfig())
    world, mesh = scene.world, trimesh.load(asset.visual_mesh, force="mesh")
    table = TablePlane(np.array([0.0, 0.0, 1.0]), world.table_height_m)
    try:
        for i in range(n):
            rng = np.random.default_rng(i)
            world.reset()
            world.spawn_object(rng)
            frame = scene.camera.capture(world.data)
            depth = sense(frame, world, "kinect", rng)
            T = world.T_world_object()
            vertices = mesh.vertices @ T[:3, :3].T + T[:3, 3]
            top = float(vertices[:, 2].max() - world.table_height_m)
            width = float(np.ptp(vertices[:, 0]))
            centre_camera = np.linalg.inv(frame.T_world_camera) @ np.append(vertices.mean(0), 1)
            centre_px = frame.intrinsics.project(centre_camera[:3])[0]
            surface = DepthSurface.of(depth, frame.intrinsics)
            yield SensedView(surface, frame.T_world_camera, table, top, width, centre_px)
    finally:
        scene.close()


def around(centre_px: np.ndarray, shape: tuple[int, int], half: int = 3) -> np.ndarray:
    """A small square rectangle mask ``(H, W)`` around a pixel."""
    return rectangle_mask(np.array([*centre_px, 2 * half, 2 * half, 0.0]), shape)


@pytest.mark.sim
@pytest.mark.parametrize(
    "make",
    [
        lambda folder: load_library().get("glass"),
        lambda folder: transparent_cylinder(folder, 0.05, 0.15),
        lambda folder: transparent_cylinder(folder, 0.085, 0.07),
    ],
    ids=["glass", "bottle", "jar"],
)
def test_an_upright_transparent_object_is_measured_from_its_depth_hole(make, tmp_path):
    # Against its mesh in its settled pose: the glass (top 7.2 cm wide, base 6 cm) comes out
    # low by about its flare, a straight cylinder within a few millimetres.
    asset = make(tmp_path)
    flare_m = 0.012 if asset.name == "glass" else 0.0
    for view in sensed_views(asset, 3):
        surface, on_it = view.surface, around(view.centre_px, view.surface.valid.shape)
        assert not surface.valid[on_it].any()  # no depth on it
        hole = hole_under(on_it, surface.valid)
        assert hole is not None
        found = measure_hole_object(
            hole, surface.points, surface.valid, surface.intrinsics, view.T_robot_camera, view.table
        )
        assert found is not None
        assert view.top_m - 0.006 - flare_m < found.height_m < view.top_m + 0.006
        assert abs(found.width_m - view.width_m) < 0.005


@pytest.mark.sim
def test_a_rectangle_over_the_glass_is_read_at_its_top_and_straight_down():
    glass = load_library().get("glass")
    view = next(sensed_views(glass, 1))
    rect = np.array([*view.centre_px, 40.0, 12.0, 30.0])  # across the glass, 30 deg in the image
    grasp = grasp_over_hole(rect, view.surface, view.T_robot_camera, view.table)
    assert grasp is not None
    robot = grasp.transformed(view.T_robot_camera)
    assert robot.position_m[2] == pytest.approx(view.top_m, abs=0.02)
    np.testing.assert_allclose(robot.approach, [0.0, 0.0, -1.0], atol=1e-9)
    assert abs(robot.jaw_axis[2]) < 1e-9  # a level jaw
    assert robot.opening_m >= view.width_m  # the jaws clear the glass however short the rectangle
    # The rectangle's centre ray passes through the grasp point.
    centre = view.surface.intrinsics.project(grasp.position_m)[0]
    np.testing.assert_allclose(centre, view.centre_px, atol=1e-6)


@pytest.mark.sim
def test_a_hole_the_table_does_not_surround_is_no_object():
    # A hole cut into the top of an opaque box: its ring is the box, not the table.
    box = load_library().get("colorful_box")
    view = next(sensed_views(box, 1))
    cut = around(view.centre_px, view.surface.valid.shape, half=4)
    depth = np.where(cut | ~view.surface.valid, np.nan, view.surface.smoothed)
    holed = DepthSurface.of(depth.astype(np.float32), view.surface.intrinsics)
    hole = hole_under(cut, holed.valid)
    assert hole is not None
    found = measure_hole_object(
        hole, holed.points, holed.valid, holed.intrinsics, view.T_robot_camera, view.table
    )
    assert found is None
    rect = np.array([*view.centre_px, 20.0, 8.0, 0.0])
    assert grasp_over_hole(rect, holed, view.T_robot_camera, view.table) is None


def test_a_hole_at_the_image_border_is_not_an_outline():
    valid = np.ones((40, 40), dtype=bool)
    valid[0:10, 5:15] = False
    rect = np.zeros((40, 40), dtype=bool)
    rect[2:6, 8:12] = True
    assert hole_under(rect, valid) is None
    valid[0, :] = True  # now enclosed
    assert hole_under(rect, valid)[2:6, 8:12].all()
    assert hole_under(rect, np.ones((40, 40), dtype=bool)) is None  # nothing missing
