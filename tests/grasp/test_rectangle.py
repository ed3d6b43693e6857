"""The grasp rectangle convention and exact rotated IoU, checked against independent references."""

import numpy as np
import pytest
from shapely.geometry import Polygon

from simgrasp.grasp.rectangle import (
    Detections,
    GraspRectangle,
    angle_difference_deg,
    rectangle_corners,
    rectangle_metric,
    rectangles_from_corners,
    rotated_iou,
    rotated_iou_pairs,
    wrap_angle_deg,
)

#: First rectangle of Cornell's pcd0100cpos.txt, corners p0..p3 as (x, y).
CORNELL_REFERENCE = np.array([[253.0, 319.7], [309.0, 324.0], [307.0, 350.0], [251.0, 345.7]])


def _random_rects(rng: np.random.Generator, n: int) -> np.ndarray:
    return np.column_stack(
        [
            rng.uniform(0, 60, n),
            rng.uniform(0, 60, n),
            rng.uniform(2, 50, n),
            rng.uniform(2, 50, n),
            rng.uniform(-90, 90, n),
        ]
    )


def _shapely_iou(a: np.ndarray, b: np.ndarray) -> float:
    pa = Polygon(rectangle_corners(a[None])[0])
    pb = Polygon(rectangle_corners(b[None])[0])
    union = pa.union(pb).area
    return pa.intersection(pb).area / union if union > 0 else 0.0


def test_cornell_reference_rectangle():
    rect = rectangles_from_corners(CORNELL_REFERENCE[None])[0]
    # opening |p1 - p0| = hypot(56, 4.3); plate |p2 - p1| = hypot(-2, 26).
    assert rect[2] == pytest.approx(np.hypot(56.0, 4.3))
    assert rect[2] == pytest.approx(56.2, abs=0.05)
    assert rect[3] == pytest.approx(np.hypot(2.0, 26.0))
    assert rect[3] == pytest.approx(26.1, abs=0.05)
    # p1 is lower in the image than p0 (y down), so the jaw edge turns clockwise as seen: theta < 0.
    assert rect[4] == pytest.approx(-np.degrees(np.arctan2(4.3, 56.0)))
    assert rect[4] == pytest.approx(-4.39, abs=0.005)
    np.testing.assert_allclose(rect[:2], CORNELL_REFERENCE.mean(axis=0))


def test_corners_round_trip():
    rng = np.random.default_rng(0)
    rects = _random_rects(rng, 200)
    back = rectangles_from_corners(rectangle_corners(rects))
    np.testing.assert_allclose(back[:, :4], rects[:, :4], atol=1e-9)
    np.testing.assert_allclose(angle_difference_deg(back[:, 4], rects[:, 4]), 0.0, atol=1e-9)


def test_corners_of_reference_match_cornell_order():
    rect = rectangles_from_corners(CORNELL_REFERENCE[None])
    # The reference is not an exact rectangle (integer-ish annotation); corners agree to ~0.2 px.
    np.testing.assert_allclose(rectangle_corners(rect)[0], CORNELL_REFERENCE, atol=0.3)


def test_angle_difference_is_modulo_180():
    assert angle_difference_deg(179.0, -179.0) == pytest.approx(2.0)
    assert angle_difference_deg(-90.0, 89.0) == pytest.approx(1.0)
    assert wrap_angle_deg(90.0) == -90.0
    assert wrap_angle_deg(-90.0) == -90.0
    assert wrap_angle_deg(270.5) == pytest.approx(-89.5)


def test_rotated_iou_matches_shapely():
    rng = np.random.default_rng(0)
    a, b = _random_rects(rng, 40), _random_rects(rng, 30)
    iou = rotated_iou(a, b)
    expected = np.array([[_shapely_iou(ra, rb) for rb in b] for ra in a])
    assert (expected > 0).mean() > 0.2  # the random pairs do overlap often
    np.testing.assert_allclose(iou, expected, atol=1e-6)


def test_rotated_iou_pairs_matches_the_matrix_diagonal():
    rng = np.random.default_rng(1)
    a, b = _random_rects(rng, 50), _random_rects(rng, 50)
    np.testing.assert_allclose(rotated_iou_pairs(a, b), np.diag(rotated_iou(a, b)), atol=1e-12)
    assert rotated_iou_pairs(np.zeros((0, 5)), np.zeros((0, 5))).shape == (0,)


def test_rotated_iou_special_cases():
    r = np.array([[10.0, 10.0, 8.0, 4.0, 30.0]])
    assert rotated_iou(r, r)[0, 0] == pytest.approx(1.0)
    flipped = r.copy()
    flipped[0, 4] += 180.0  # the same rectangle
    assert rotated_iou(r, flipped)[0, 0] == pytest.approx(1.0)
    far = r + np.array([[100.0, 0, 0, 0, 0]])
    assert rotated_iou(r, far)[0, 0] == 0.0


def test_rectangle_metric_thresholds():
    gt = np.array([[50.0, 50.0, 40.0, 20.0, 10.0]])
    assert rectangle_metric(np.array([50.0, 50.0, 40.0, 20.0, 35.0]), gt)  # 25 deg off
    assert not rectangle_metric(np.array([50.0, 50.0, 40.0, 20.0, 41.0]), gt)  # 31 deg off
    assert not rectangle_metric(np.array([90.0, 50.0, 40.0, 20.0, 10.0]), gt)  # no overlap
    assert not rectangle_metric(gt[0], np.zeros((0, 5)))


def test_grasp_rectangle_wraps_and_round_trips():
    g = GraspRectangle.from_array(np.array([1.0, 2.0, 3.0, 4.0, 100.0]))
    assert g.theta_deg == pytest.approx(-80.0)
    np.testing.assert_allclose(GraspRectangle.from_array(g.to_array()).to_array(), g.to_array())


def test_detections_select_like_a_container_and_stay_sorted():
    rects = np.array([[10.0 * i, 0.0, 20.0, 10.0, 0.0] for i in range(4)])
    scores = np.array([0.2, 0.9, 0.6, 0.4])
    detections = Detections(rects, scores)
    np.testing.assert_array_equal(detections.scores, [0.9, 0.6, 0.4, 0.2])
    np.testing.assert_array_equal(detections.rects[:, 0], [10.0, 20.0, 30.0, 0.0])
    assert len(detections.above(0.5)) == 2 and detections.above(0.95).scores.size == 0
    np.testing.assert_array_equal(detections.top(3).scores, [0.9, 0.6, 0.4])
    assert len(detections.top(10)) == 4
    np.testing.assert_array_equal(detections[1].rects, [[20.0, 0.0, 20.0, 10.0, 0.0]])
    np.testing.assert_array_equal(detections[-1].scores, [0.2])
    mask = np.array([True, False, True, False])
    np.testing.assert_array_equal(detections[mask].scores, [0.9, 0.4])
    np.testing.assert_array_equal(detections[np.array([3, 0])].scores, [0.9, 0.2])
    assert len(Detections.empty()) == 0 and Detections.empty().rects.shape == (0, 5)


def test_a_degenerate_rectangle_has_jaccard_zero_never_above_one():
    box = np.array([[50.0, 50.0, 40.0, 20.0, 0.0]])
    for theta in (0.0, 30.0, 90.0):
        segment = np.array([[50.0, 50.0, 0.0, 10.0, theta]])  # zero width: no area
        assert rotated_iou(segment, box)[0, 0] == 0.0
        assert rotated_iou(box, segment)[0, 0] == 0.0
    rng = np.random.default_rng(0)
    rects = np.column_stack(
        [rng.uniform(0, 100, (50, 2)), rng.uniform(0, 40, (50, 2)), rng.uniform(-90, 90, 50)]
    )
    iou = rotated_iou(rects, rects)
    assert np.all((iou >= 0) & (iou <= 1 + 1e-9))
