"""The rectangle metric at its two thresholds (Jaccard 0.25, angle 30 degrees), each side
of each checked against an independent reference: shapely's polygons for the Jaccard index,
the angle between the jaw lines (arccos of their unit vectors' dot product) for the angle.

Two 40 x 20 px rectangles of the same angle, one slid by ``d`` along their 40 px side,
overlap in ``(40 - d) x 20``: Jaccard ``L / (80 - L)`` with ``L = 40 - d``, which is 0.25 at
``L = 16``, i.e. ``d = 24`` px.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import Polygon

from simgrasp.grasp.rectangle import (
    METRIC_ANGLE_DEG,
    METRIC_JACCARD,
    rectangle_corners,
    rectangle_metric,
    rotated_iou,
    rotated_iou_pairs,
)

#: The slide [px] at which two 40 x 20 rectangles have Jaccard exactly 0.25.
SLIDE_AT_QUARTER_PX = 24.0
#: A step either side of a threshold [px or deg]: far above rounding, far below any effect.
EPS = 1e-6


def _shapely_jaccard(a: np.ndarray, b: np.ndarray) -> float:
    pa, pb = (Polygon(rectangle_corners(r[None])[0]) for r in (a, b))
    return pa.intersection(pb).area / pa.union(pb).area


def _line_angle_deg(a_deg: float, b_deg: float) -> float:
    """The angle [deg] between two undirected lines at ``a_deg`` and ``b_deg``, in [0, 90]."""
    ua = np.array([math.cos(math.radians(a_deg)), math.sin(math.radians(a_deg))])
    ub = np.array([math.cos(math.radians(b_deg)), math.sin(math.radians(b_deg))])
    return math.degrees(math.acos(min(1.0, abs(float(ua @ ub)))))


def _slid(theta_deg: float, slide_px: float) -> tuple[np.ndarray, np.ndarray]:
    """A 40 x 20 ground truth at ``theta_deg`` and the same rectangle slid ``slide_px`` along
    its 40 px side (the jaw axis ``(cos t, -sin t)`` in image coordinates)."""
    t = math.radians(theta_deg)
    gt = np.array([120.0, 80.0, 40.0, 20.0, theta_deg])
    prediction = gt + np.array([slide_px * math.cos(t), -slide_px * math.sin(t), 0.0, 0.0, 0.0])
    return prediction, gt


def test_the_thresholds_are_the_papers():
    assert (METRIC_JACCARD, METRIC_ANGLE_DEG) == (0.25, 30.0)


@pytest.mark.parametrize("theta_deg", [0.0, 17.0, -63.0, 89.5])
def test_jaccard_just_above_a_quarter_passes_and_just_below_fails(theta_deg):
    above, gt = _slid(theta_deg, SLIDE_AT_QUARTER_PX - EPS)
    below, _ = _slid(theta_deg, SLIDE_AT_QUARTER_PX + EPS)
    # the reference puts each on its side of 0.25, by about 1e-7 (d Jaccard / d slide = -1/16)
    assert 0.25 < _shapely_jaccard(above, gt) < 0.25 + 1e-6
    assert 0.25 - 1e-6 < _shapely_jaccard(below, gt) < 0.25
    for prediction in (above, below):
        assert rotated_iou(prediction[None], gt[None])[0, 0] == pytest.approx(
            _shapely_jaccard(prediction, gt), abs=1e-12
        )
        assert rotated_iou_pairs(prediction[None], gt[None])[0] == pytest.approx(
            _shapely_jaccard(prediction, gt), abs=1e-12
        )
    assert rectangle_metric(above, gt[None])
    assert not rectangle_metric(below, gt[None])


def test_jaccard_exactly_a_quarter_does_not_exceed_it():
    # axis-aligned with integer corners: every crossing is exact, the Jaccard is 320 / 1280
    prediction, gt = _slid(0.0, SLIDE_AT_QUARTER_PX)
    assert rotated_iou(prediction[None], gt[None])[0, 0] == 0.25
    assert _shapely_jaccard(prediction, gt) == 0.25
    assert not rectangle_metric(prediction, gt[None])  # "exceeds 0.25": strictly


def test_the_jaccard_threshold_argument_moves_the_boundary():
    prediction, gt = _slid(0.0, 30.0)  # L = 10: Jaccard 10 / 70 = 1/7
    assert _shapely_jaccard(prediction, gt) == pytest.approx(1 / 7, abs=1e-12)
    assert not rectangle_metric(prediction, gt[None])
    assert rectangle_metric(prediction, gt[None], jaccard_threshold=1 / 7 - EPS)
    assert not rectangle_metric(prediction, gt[None], jaccard_threshold=1 / 7 + EPS)


@pytest.mark.parametrize(
    ("gt_deg", "turn_deg"),
    [(0.0, 30.0), (10.0, -30.0), (80.0, 30.0), (-75.0, -30.0), (89.0, 150.0)],
)
def test_an_angle_just_under_30_degrees_passes_and_just_over_fails(gt_deg, turn_deg):
    # the direction that opens the angle between the lines (past 90 deg, turning on closes it)
    sign = math.copysign(1.0, turn_deg) * (1.0 if abs(turn_deg) < 90.0 else -1.0)
    gt = np.array([[100.0, 100.0, 40.0, 20.0, gt_deg]])
    inside, outside = gt[0].copy(), gt[0].copy()
    inside[4] = gt_deg + turn_deg - sign * EPS
    outside[4] = gt_deg + turn_deg + sign * EPS
    # the reference: the angle between the jaw lines, and the overlap is no concern at 30 deg
    assert 30.0 - 2 * EPS < _line_angle_deg(inside[4], gt_deg) < 30.0
    assert 30.0 < _line_angle_deg(outside[4], gt_deg) < 30.0 + 2 * EPS
    assert _shapely_jaccard(inside, gt[0]) > 0.4 and _shapely_jaccard(outside, gt[0]) > 0.4
    assert rectangle_metric(inside, gt)
    assert not rectangle_metric(outside, gt)


def test_an_angle_exactly_30_degrees_off_fails():
    gt = np.array([[100.0, 100.0, 40.0, 20.0, 10.0]])
    prediction = gt[0] + np.array([0.0, 0.0, 0.0, 0.0, 30.0])
    assert not rectangle_metric(prediction, gt)  # "below 30 degrees": strictly


def test_the_angle_threshold_argument_moves_the_boundary():
    gt = np.array([[100.0, 100.0, 40.0, 20.0, 0.0]])
    prediction = np.array([100.0, 100.0, 40.0, 20.0, 12.0])
    assert rectangle_metric(prediction, gt, angle_threshold_deg=12.0 + EPS)
    assert not rectangle_metric(prediction, gt, angle_threshold_deg=12.0 - EPS)


def test_one_ground_truth_must_pass_both_thresholds():
    prediction = np.array([100.0, 100.0, 40.0, 20.0, 0.0])
    # one truth with the right angle but no overlap, one overlapping fully at 45 degrees
    far_aligned = np.array([300.0, 100.0, 40.0, 20.0, 0.0])
    turned = np.array([100.0, 100.0, 40.0, 20.0, 45.0])
    assert not rectangle_metric(prediction, np.stack([far_aligned, turned]))
    slid, _ = _slid(0.0, 10.0)  # Jaccard 30 / 50 at the same angle
    truths = np.stack([far_aligned, turned, slid - np.array([20.0, 20.0, 0, 0, 0])])
    assert not rectangle_metric(prediction, truths)
    assert rectangle_metric(
        prediction, np.stack([far_aligned, turned, prediction + [5, 0, 0, 0, 0]])
    )


def test_no_ground_truth_is_never_correct():
    assert not rectangle_metric(np.array([1.0, 2.0, 3.0, 4.0, 5.0]), np.zeros((0, 5)))
