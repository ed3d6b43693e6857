"""Anchor grid positions, angles and cells against hand-computed values."""

import numpy as np
import pytest

from simgrasp.detectors.oriented_anchor.anchors import AnchorGrid, anchor_angles_deg, angle_bin
from simgrasp.detectors.oriented_anchor.config import DetectorConfig


def test_anchor_angles_tile_the_half_circle_without_duplicate():
    np.testing.assert_allclose(anchor_angles_deg(4), [-67.5, -22.5, 22.5, 67.5])
    np.testing.assert_allclose(anchor_angles_deg(6), [-75, -45, -15, 15, 45, 75])
    # k = 8: spacing 22.5, first at -90 + 11.25.
    np.testing.assert_allclose(anchor_angles_deg(8), -78.75 + 22.5 * np.arange(8))


def test_anchor_grid_positions_and_order():
    grid = AnchorGrid(grid_hw=(2, 3), stride_px=16, size_px=24.0, k=4)
    rects = grid.rects()
    assert rects.shape == (2 * 3 * 4, 5)
    # Cell (0, 0): pixels 0..15, centre 7.5. All anchors 24 x 24.
    np.testing.assert_allclose(rects[:4, :2], [[7.5, 7.5]] * 4)
    np.testing.assert_allclose(rects[:, 2:4], 24.0)
    # index (row * 3 + col) * 4 + a; row 1, col 2, a 1 -> 21: centre (2*16+7.5, 1*16+7.5).
    np.testing.assert_allclose(rects[21], [39.5, 23.5, 24.0, 24.0, -22.5])
    np.testing.assert_allclose(rects[4 * 5 + 3], [39.5, 23.5, 24.0, 24.0, 67.5])


def test_paper_grids():
    c4 = DetectorConfig(feature="c4").anchor_grid((320, 320))
    c5 = DetectorConfig(feature="c5", k=6).anchor_grid((320, 320))
    assert (c4.grid_hw, c4.stride_px, c4.size_px, c4.num_anchors) == ((20, 20), 16, 24.0, 1600)
    assert (c5.grid_hw, c5.stride_px, c5.size_px, c5.num_anchors) == ((10, 10), 32, 48.0, 600)


def test_cell_index_boundaries():
    grid = AnchorGrid(grid_hw=(2, 3), stride_px=16, size_px=24.0, k=4)
    xy = np.array(
        [[-0.5, -0.5], [15.49, 0.0], [15.5, 0.0], [47.49, 31.49], [47.5, 0.0], [0, -0.51]]
    )
    np.testing.assert_array_equal(grid.cell_index(xy), [0, 0, 1, 5, -1, -1])


@pytest.mark.parametrize("k", [4, 6, 8])
def test_angle_bin_is_half_open(k):
    angles = anchor_angles_deg(k)
    half = 90.0 / k
    np.testing.assert_array_equal(angle_bin(angles, k), np.arange(k))
    np.testing.assert_array_equal(angle_bin(angles - half, k), np.arange(k))  # lower edge: in
    np.testing.assert_array_equal(angle_bin(angles + half - 1e-9, k), np.arange(k))
    assert angle_bin(np.array([90.0]), k)[0] == 0  # 90 wraps to -90
