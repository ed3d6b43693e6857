"""GG-CNN's target maps against an independent computation: which pixels are 1, the angle
and width encoding, and which rectangle wins where two overlap."""

import numpy as np
from matplotlib.path import Path as PolygonPath

from simgrasp.detectors.ggcnn.targets import centre_third, grasp_maps
from simgrasp.grasp.rectangle import rectangle_corners

SCALE_PX = 150.0


def test_an_axis_aligned_rectangle_fills_its_hand_computed_centre_third():
    # theta 0: the jaw (w) axis is image x. w = 30 -> the centre third is 10 px wide, so
    # |x - 10| <= 5: columns 5..15; h = 10: |y - 10| <= 5: rows 5..15; 11 x 11 pixels.
    maps = grasp_maps(np.array([[10.0, 10.0, 30.0, 10.0, 0.0]]), (24, 32), SCALE_PX)
    expected = np.zeros((24, 32), dtype=bool)
    expected[5:16, 5:16] = True
    np.testing.assert_array_equal(maps[0] == 1.0, expected)
    assert maps[0].sum() == 121
    # cos 0 = 1, sin 0 = 0, width 30 / 150 = 0.2 inside; everything 0 outside.
    np.testing.assert_allclose(maps[1:, expected].T, np.tile([1.0, 0.0, 0.2], (121, 1)), atol=1e-7)
    assert not maps[:, ~expected].any()


def test_a_rotated_rectangle_matches_polygon_containment_and_encodes_2_theta():
    rect = np.array([41.3, 37.8, 45.0, 20.0, 30.0])
    maps = grasp_maps(rect[None], (80, 90), SCALE_PX)
    # Independent: matplotlib's point-in-polygon test of every pixel centre (x = col, y = row)
    # against the corners of the rectangle shrunk to w / 3.
    corners = rectangle_corners(np.array([[41.3, 37.8, 15.0, 20.0, 30.0]]))[0]
    rows, cols = np.mgrid[0:80, 0:90]
    centres = np.column_stack([cols.ravel(), rows.ravel()])
    inside = PolygonPath(corners).contains_points(centres).reshape(80, 90)
    np.testing.assert_array_equal(maps[0] == 1.0, inside)
    assert inside.sum() > 250  # ~ 15 * 20 = 300 px
    # theta 30 deg: cos 60 = 0.5, sin 60 = sqrt(3) / 2; width 45 / 150 = 0.3.
    np.testing.assert_allclose(maps[1, inside], 0.5, atol=1e-6)
    np.testing.assert_allclose(maps[2, inside], np.sqrt(3) / 2, atol=1e-6)
    np.testing.assert_allclose(maps[3, inside], 0.3, atol=1e-6)
    assert not maps[:, ~inside].any()


def test_the_encoding_is_the_same_for_theta_and_theta_plus_180():
    a = grasp_maps(np.array([[30.0, 30.0, 36.0, 18.0, -90.0]]), (60, 60), SCALE_PX)
    b = grasp_maps(np.array([[30.0, 30.0, 36.0, 18.0, 90.0]]), (60, 60), SCALE_PX)
    np.testing.assert_allclose(a, b, atol=1e-6)
    # cos(2 * -90 deg) = -1, sin = 0: a grasp along image y.
    np.testing.assert_allclose(a[1:3, 30, 30], [-1.0, 0.0], atol=1e-6)


def test_where_rectangles_overlap_the_later_one_wins():
    first = [20.0, 20.0, 30.0, 12.0, 0.0]
    second = [22.0, 20.0, 60.0, 12.0, 45.0]
    maps = grasp_maps(np.array([first, second]), (40, 40), SCALE_PX)
    # pixel (20, 20) is in both centre thirds: it holds the second's angle and width.
    np.testing.assert_allclose(maps[:, 20, 20], [1.0, 0.0, 1.0, 0.4], atol=1e-6)
    swapped = grasp_maps(np.array([second, first]), (40, 40), SCALE_PX)
    np.testing.assert_allclose(swapped[:, 20, 20], [1.0, 1.0, 0.0, 0.2], atol=1e-6)


def test_wide_openings_are_clipped_to_the_width_scale_and_off_image_parts_ignored():
    maps = grasp_maps(np.array([[2.0, 2.0, 300.0, 10.0, 0.0]]), (20, 20), SCALE_PX)
    assert maps[3].max() == 1.0  # 300 px clipped to 150 px
    assert maps[0, 0, 0] == 1.0  # the part inside the image is drawn
    assert grasp_maps(np.zeros((0, 5)), (8, 8), SCALE_PX).shape == (4, 8, 8)
    np.testing.assert_array_equal(centre_third(np.array([[1, 2, 9, 4, 5]]))[0], [1, 2, 3, 4, 5])
