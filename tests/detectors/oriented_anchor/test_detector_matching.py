"""Angle and Jaccard Matching against brute-force Python references."""

import numpy as np
import pytest

from simgrasp.detectors.oriented_anchor.anchors import AnchorGrid
from simgrasp.detectors.oriented_anchor.matching import angle_matching, jaccard_matching
from simgrasp.grasp.rectangle import angle_difference_deg, rotated_iou, wrap_angle_deg


def _random_batch(rng, num_images, per_image, k):
    n = num_images * per_image
    theta = rng.uniform(-90, 90, n)
    # A quarter of the angles sit exactly on a bin edge, to exercise the tie rule.
    edges = -90.0 + (180.0 / k) * rng.integers(0, k, n)
    theta = np.where(rng.random(n) < 0.25, edges, theta)
    # Clustered centres so that several GTs share a cell; some outside the image.
    centres = rng.uniform(-10, 330, (n, 2))
    centres[: n // 3] = rng.uniform(100, 130, (n // 3, 2))
    rects = np.column_stack([centres, rng.uniform(14, 40, (n, 2)), theta])
    return rects, np.repeat(np.arange(num_images), per_image)


def _angle_reference(grid, rects, image, num_images):
    anchors = grid.rects()
    half = 90.0 / grid.k
    out = np.full((num_images, grid.num_anchors), -1)
    s = grid.stride_px
    for b in range(num_images):
        for a, (xa, ya, _, _, ta) in enumerate(anchors):
            col, row = (xa - (s - 1) / 2) / s, (ya - (s - 1) / 2) / s
            best = None
            for g in np.flatnonzero(image == b):
                x, y, _, _, t = rects[g]
                in_cell = (
                    col * s - 0.5 <= x < (col + 1) * s - 0.5
                    and row * s - 0.5 <= y < (row + 1) * s - 0.5
                )
                d = float(wrap_angle_deg(t - ta))
                if in_cell and -half <= d < half:
                    key = (abs(d), float(np.hypot(x - xa, y - ya)), g)
                    best = key if best is None or key < best else best
            if best is not None:
                out[b, a] = best[2]
    return out


@pytest.mark.parametrize("k", [4, 6, 8])
def test_angle_matching_equals_brute_force(k):
    rng = np.random.default_rng(k)
    grid = AnchorGrid((8, 8), 16, 24.0, k)  # a 128 x 128 image
    rects, image = _random_batch(rng, 3, 30, k)
    rects[:, :2] *= 128 / 320
    match = angle_matching(grid, rects, image, 3)
    expected = _angle_reference(grid, rects, image, 3)
    assert (expected >= 0).sum() > 20
    np.testing.assert_array_equal(match.gt_index, expected)


def test_angle_matching_gives_every_lone_gt_one_anchor_within_half_spacing():
    grid = AnchorGrid((20, 20), 16, 24.0, 4)
    rng = np.random.default_rng(0)
    cells = rng.choice(400, 50, replace=False)
    centres = np.column_stack([cells % 20, cells // 20]) * 16 + 7.5 + rng.uniform(-7, 7, (50, 2))
    rects = np.column_stack([centres, np.full((50, 2), 30.0), rng.uniform(-90, 90, 50)])
    match = angle_matching(grid, rects, np.zeros(50, int), 1)
    assert match.positive.sum() == 50
    anchors = grid.rects()[np.flatnonzero(match.positive[0])]
    gts = rects[match.gt_index[0][match.positive[0]]]
    assert np.all(angle_difference_deg(gts[:, 4], anchors[:, 4]) <= 22.5)


def test_angle_tie_goes_to_the_larger_anchor_angle():
    grid = AnchorGrid((1, 1), 16, 24.0, 4)
    match = angle_matching(grid, np.array([[7.5, 7.5, 30, 20, 0.0]]), np.array([0]), 1)
    np.testing.assert_array_equal(match.gt_index, [[-1, -1, 0, -1]])  # anchors -67.5..67.5


def _jaccard_reference(grid, rects, image, num_images):
    anchors = grid.rects()
    out = np.full((num_images, grid.num_anchors), -1)
    for b in range(num_images):
        members = np.flatnonzero(image == b)
        if len(members) == 0:
            continue
        iou = rotated_iou(anchors, rects[members])  # (A, G_b), no prefilter
        best = iou.argmax(axis=1)
        ok = iou[np.arange(len(anchors)), best] >= 0.5
        out[b, ok] = members[best[ok]]
    return out


@pytest.mark.parametrize("k", [4, 6])
def test_jaccard_matching_equals_brute_force(k):
    rng = np.random.default_rng(10 + k)
    grid = AnchorGrid((6, 6), 16, 24.0, k)
    rects, image = _random_batch(rng, 2, 25, k)
    rects[:, :2] *= 96 / 320
    rects[:, 2:4] = rng.uniform(18, 32, (len(rects), 2))
    match = jaccard_matching(grid, rects, image, 2)
    expected = _jaccard_reference(grid, rects, image, 2)
    assert (expected >= 0).sum() > 10
    np.testing.assert_array_equal(match.gt_index, expected)


def test_matchers_accept_an_empty_batch():
    grid = AnchorGrid((4, 4), 16, 24.0, 4)
    for matcher in (angle_matching, jaccard_matching):
        match = matcher(grid, np.zeros((0, 5)), np.zeros(0, int), 2)
        assert match.gt_index.shape == (2, 64) and not match.positive.any()
