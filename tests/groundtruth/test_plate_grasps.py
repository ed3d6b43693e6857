"""The plate closing model against footprints whose grasps follow from plane geometry
(shapely, computed independently of the height-map profile)."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
import trimesh
from shapely.geometry import Polygon, box

from simgrasp.groundtruth.plate_grasps import (
    ACROSS_SAMPLES,
    MIN_BEARING,
    PROFILE_STEP_M,
    PlateGeometry,
    height_map,
    sample_plate_grasps,
)

GEOMETRY = PlateGeometry(
    max_width_m=0.10,
    plate_m=0.02,
    finger_reach_m=0.04,
    finger_clearance_m=0.022,
    min_centre_height_m=0.004,
    friction_coef=0.4,
)


def _extruded(footprint: Polygon, height_m: float) -> trimesh.Trimesh:
    """A prism of ``footprint`` (one polygon or several) from z = 0 to ``height_m``."""
    pieces = getattr(footprint, "geoms", [footprint])
    return trimesh.util.concatenate([trimesh.creation.extrude_polygon(p, height_m) for p in pieces])


def _grasps(mesh: trimesh.Trimesh, n_lines: int = 300, seed: int = 0):
    return sample_plate_grasps(mesh, np.random.default_rng(seed), n_lines, GEOMETRY)


def _band_extent(
    footprint, centre_xy: np.ndarray, axis_xy: np.ndarray, reach: float
) -> tuple[float, float]:
    """(min, max) jaw coordinate [m] of the footprint inside the plate's band: the strip
    ``plate_m`` wide along the jaw axis through ``centre_xy``, ``reach`` [m] either way."""
    across = np.array([-axis_xy[1], axis_xy[0]])
    half = 0.5 * GEOMETRY.plate_m
    corners = [
        centre_xy - reach * axis_xy - half * across,
        centre_xy + reach * axis_xy - half * across,
        centre_xy + reach * axis_xy + half * across,
        centre_xy - reach * axis_xy + half * across,
    ]
    inside = footprint.intersection(Polygon(corners))
    points = np.array([c for g in getattr(inside, "geoms", [inside]) for c in g.exterior.coords])
    u = (points - centre_xy) @ axis_xy
    return float(u.min()), float(u.max())


def _assert_widths_span_the_band(grasps, footprint) -> None:
    """Each grasp's contacts lie where the footprint leaves the plate's band along its jaw
    axis (material beyond the fingers' landing does not count), midway between them, within
    the model's resolution: a grid step at each end, and where the band crosses an edge at a
    slant, half the spacing of the samples across the plate at each end."""
    spacing = GEOMETRY.plate_m / (ACROSS_SAMPLES - 1)
    for centre, axis, width in zip(grasps.centre, grasps.axis, grasps.width_m, strict=True):
        reach = 0.5 * width + 0.5 * GEOMETRY.finger_clearance_m
        low, high = _band_extent(footprint, centre[:2], axis[:2], reach)
        assert width == pytest.approx(high - low, abs=2.0 * PROFILE_STEP_M + spacing)
        assert 0.5 * (low + high) == pytest.approx(0.0, abs=PROFILE_STEP_M + 0.5 * spacing)


def test_a_box_is_gripped_across_its_band_at_any_angle():
    footprint = box(-0.015, -0.03, 0.015, 0.03)
    grasps = _grasps(_extruded(footprint, 0.04))
    assert len(grasps) >= 100
    assert np.all(np.abs(grasps.axis[:, 2]) == 0.0)
    _assert_widths_span_the_band(grasps, footprint)
    # Square across the 3 cm side the plates bear on the whole face; at a slant on a corner.
    # (square lines whose band lies wholly on the box: 1 cm plate halves, 1 mm grid)
    square = (np.abs(grasps.axis[:, 0]) > np.cos(np.deg2rad(3.0))) & (
        np.abs(grasps.centre[:, 1]) < 0.03 - 0.012
    )
    slant = (np.abs(grasps.axis[:, 0]) < np.cos(np.deg2rad(25.0))) & (
        np.abs(grasps.axis[:, 1]) < 0.9
    )
    assert square.any() and slant.any()
    assert np.all(grasps.quality[square] == 1.0)
    assert np.all(grasps.quality[slant] < 1.0)


def test_the_top_and_the_centre_follow_the_fingers_reach():
    height = 0.10  # taller than the reach: the fingertips stop 4 cm below the top
    grasps = _grasps(_extruded(box(-0.015, -0.03, 0.015, 0.03), height))
    top = grasps.centre[:, 2] + grasps.top_z
    np.testing.assert_allclose(top, height, atol=1e-9)
    np.testing.assert_allclose(
        grasps.centre[:, 2], height - 0.5 * GEOMETRY.finger_reach_m, atol=1e-9
    )
    low = _grasps(_extruded(box(-0.015, -0.03, 0.015, 0.03), 0.02))
    # A 2 cm box: the fingertips stop 4 mm above the table, the centre half way up from there.
    np.testing.assert_allclose(low.centre[:, 2], 0.5 * (0.02 + GEOMETRY.min_centre_height_m))


def test_a_box_wider_than_the_jaws_is_gripped_only_across_its_narrow_side():
    footprint = box(-0.02, -0.07, 0.02, 0.07)
    grasps = _grasps(_extruded(footprint, 0.03))
    assert len(grasps) > 0
    assert np.all(grasps.width_m <= GEOMETRY.max_width_m)
    _assert_widths_span_the_band(grasps, footprint)
    # Along the 14 cm side no chord fits: within 15 degrees of y every band is too long.
    assert np.all(np.abs(grasps.axis[:, 1]) < np.cos(np.deg2rad(15.0)))


def test_a_plate_thinner_than_the_fingertip_clearance_has_no_grasp():
    assert len(_grasps(_extruded(box(-0.03, -0.03, 0.03, 0.03), 0.003))) == 0


def test_two_bars_close_together_are_gripped_only_as_a_pair():
    # Two 1 cm bars 1 cm apart (like closed pliers' handles): a finger cannot come down in
    # the gap, so no grasp holds one bar alone; across both the jaws span the outer faces.
    footprint = shapely.union(box(-0.015, -0.05, -0.005, 0.05), box(0.005, -0.05, 0.015, 0.05))
    grasps = _grasps(_extruded(footprint, 0.012), n_lines=400)
    assert len(grasps) > 0
    _assert_widths_span_the_band(grasps, footprint)
    square = np.abs(grasps.axis[:, 0]) > np.cos(np.deg2rad(2.0))
    assert square.any()
    np.testing.assert_allclose(grasps.width_m[square], 0.03, atol=2e-3)
    assert np.all(grasps.width_m >= 0.03 - 2e-3)
    # The pair's middle lies in the gap when square, between the bars' centrelines always.
    np.testing.assert_allclose(grasps.centre[square, 0], 0.0, atol=1.5e-3)
    assert np.all(np.abs(grasps.centre[:, 0]) < 0.01)


def test_a_bar_far_from_its_twin_is_gripped_alone_and_near_square():
    footprint = shapely.union(box(-0.06, -0.05, -0.045, 0.05), box(0.045, -0.05, 0.06, 0.05))
    grasps = _grasps(_extruded(footprint, 0.02), n_lines=400)
    # 9 cm between the bars' inner faces leave room for a finger, and 12 cm across both is
    # too wide for the jaws: every grasp holds one bar (along it, too, where it fits).
    assert len(grasps) > 0
    _assert_widths_span_the_band(grasps, footprint)
    x = np.abs(grasps.centre[:, 0])
    assert np.all((x > 0.045 - 0.005) & (x < 0.06 + 0.005))  # a slant's middle may hang off
    assert np.all(grasps.quality >= MIN_BEARING)
    # A squeeze turns a bar crossed at a slant towards square, dragging it: the grasps cross
    # near square (at a bar's ends a slant can find no narrower width to turn to).
    off_square = np.degrees(np.arccos(np.abs(grasps.axis[:, 0])))
    assert np.mean(off_square < 20.0) > 0.75
    assert np.all(off_square < 60.0)


def test_a_ring_is_gripped_across_its_diameter_and_across_its_wall():
    ring = shapely.Point(0, 0).buffer(0.046, 64).difference(shapely.Point(0, 0).buffer(0.036, 64))
    grasps = _grasps(_extruded(ring, 0.024), n_lines=600)
    through_centre = np.linalg.norm(grasps.centre[:, :2], axis=1) < 0.003
    assert through_centre.any()
    np.testing.assert_allclose(grasps.width_m[through_centre], 0.092, atol=3e-3)
    wall = grasps.width_m < 0.02
    assert wall.any()
    # A wall grasp's middle lies in the wall; the finger inside lands in the 7.2 cm hole.
    radius = np.linalg.norm(grasps.centre[wall, :2], axis=1)
    assert np.all((radius > 0.036 - 2e-3) & (radius < 0.046 + 2e-3))


def test_the_height_map_matches_the_mesh_top():
    mesh = trimesh.creation.cylinder(radius=0.02, height=0.05)
    heights = height_map(mesh)
    inside = np.linalg.norm(heights.footprint_xy_m(), axis=1)
    assert inside.max() <= 0.02 + 1e-9
    centre = heights.at(np.array([[0.0, 0.0], [0.015, 0.0], [0.05, 0.0]]))
    np.testing.assert_allclose(centre[:2], 0.025)
    assert centre[2] == -np.inf
