"""Rotated IoU and the rectangle convention by properties (hypothesis), against shapely.

For every pair drawn, degenerate ones included (a zero side, coincident corners, a segment
inside a box, identical rectangles): the Jaccard index lies in [0, 1], is symmetric, is the
same from :func:`rotated_iou` and :func:`rotated_iou_pairs`, and equals shapely's polygon
intersection over union within 1e-9. Sides are drawn as 0 or at least 0.5 px: below that the
shoelace rounding of any implementation (shapely's too) exceeds 1e-9 of a tiny union.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon

from simgrasp.grasp.rectangle import (
    angle_difference_deg,
    intersection_area,
    rectangle_corners,
    rectangles_from_corners,
    rotated_iou,
    rotated_iou_pairs,
    wrap_angle_deg,
)
from tests.hypothesis_settings import DETERMINISTIC

#: Agreement with shapely on the Jaccard index (absolute).
JACCARD_TOLERANCE = 1e-9
#: How far above 1 rounding may put the Jaccard index of identical rectangles.
ROUNDING = 1e-12

# No subnormal floats: a detector built earlier in the session flushes them to zero
# process-wide (torch.set_flush_denormal), and hypothesis refuses to draw them then.
coordinate_px = st.floats(-200.0, 200.0, allow_nan=False, allow_subnormal=False)
side_px = st.one_of(st.just(0.0), st.floats(0.5, 120.0, allow_nan=False, allow_subnormal=False))
angle_deg = st.floats(-360.0, 360.0, allow_nan=False, allow_subnormal=False)
rectangle = st.tuples(coordinate_px, coordinate_px, side_px, side_px, angle_deg).map(np.array)


def _shapely_jaccard(a: np.ndarray, b: np.ndarray) -> float:
    pa, pb = (Polygon(rectangle_corners(r[None])[0]) for r in (a, b))
    union = pa.union(pb).area
    return pa.intersection(pb).area / union if union > 0 else 0.0


def _near(a: np.ndarray, shift_px: float, turn_deg: float, scale: float) -> np.ndarray:
    """``a`` moved, turned and scaled: a pair that overlaps far more often than two draws."""
    return a + np.array(
        [shift_px, -0.5 * shift_px, a[2] * (scale - 1), a[3] * (1 - scale), turn_deg]
    )


pairs = st.one_of(
    st.tuples(rectangle, rectangle),
    st.builds(
        lambda a, shift, turn, scale: (a, _near(a, shift, turn, scale)),
        rectangle,
        st.floats(-30.0, 30.0, allow_subnormal=False),
        st.floats(-90.0, 90.0, allow_subnormal=False),
        st.floats(0.5, 1.5, allow_subnormal=False),
    ),
)

BOX = np.array([50.0, 50.0, 40.0, 20.0, 0.0])


@settings(max_examples=400, **DETERMINISTIC)
@given(pairs)
@example((np.array([50.0, 50.0, 0.0, 10.0, 0.0]), BOX))  # the issue's 3.0: a segment in a box
@example((np.array([50.0, 50.0, 0.0, 0.0, 0.0]), BOX))  # a point: all four corners coincide
@example((np.array([50.0, 50.0, 40.0, 0.0, 0.0]), BOX))  # a segment along the box's edge line
@example((BOX, BOX))
@example((BOX, BOX + np.array([0.0, 0.0, 0.0, 0.0, 180.0])))  # the same rectangle
@example((BOX, BOX + np.array([40.0, 0.0, 0.0, 0.0, 0.0])))  # touching along an edge
@example((BOX, BOX + np.array([40.0, 20.0, 0.0, 0.0, 0.0])))  # touching at a corner
@example((BOX, np.array([50.0, 50.0, 20.0, 40.0, 90.0])))  # the same, described turned
def test_jaccard_is_in_0_1_symmetric_and_agrees_with_shapely(pair):
    a, b = pair
    expected = _shapely_jaccard(a, b)
    ab = rotated_iou(a[None], b[None])[0, 0]
    ba = rotated_iou(b[None], a[None])[0, 0]
    pair_ab = rotated_iou_pairs(a[None], b[None])[0]
    pair_ba = rotated_iou_pairs(b[None], a[None])[0]
    for value in (ab, ba, pair_ab, pair_ba):
        assert 0.0 <= value <= 1.0 + ROUNDING
        assert value == pytest.approx(expected, abs=JACCARD_TOLERANCE)
    assert ab == pytest.approx(ba, abs=JACCARD_TOLERANCE)


@settings(max_examples=200, **DETERMINISTIC)
@given(pairs)
def test_intersection_never_exceeds_the_smaller_rectangle(pair):
    a, b = pair
    inter = intersection_area(a[None], b[None])[0, 0]
    smaller = min(abs(a[2] * a[3]), abs(b[2] * b[3]))
    assert 0.0 <= inter <= smaller * (1 + ROUNDING) + ROUNDING
    if smaller == 0.0:
        assert inter == 0.0 and rotated_iou(a[None], b[None])[0, 0] == 0.0


@settings(max_examples=200, **DETERMINISTIC)
@given(pairs, st.sampled_from([(1, 1), (-1, 1), (1, -1), (-1, -1)]))
def test_a_negative_side_describes_the_same_rectangle(pair, signs):
    # w -> -w (or h -> -h) mirrors the corner order (the corners turn the other way) but not
    # the rectangle: the Jaccard index is the same, from either side of the pair
    a, b = pair
    signed = a * np.array([1.0, 1.0, signs[0], signs[1], 1.0])
    expected = _shapely_jaccard(a, b)
    assert rotated_iou(signed[None], b[None])[0, 0] == pytest.approx(expected, abs=1e-9)
    assert rotated_iou(b[None], signed[None])[0, 0] == pytest.approx(expected, abs=1e-9)
    assert rotated_iou_pairs(b[None], signed[None])[0] == pytest.approx(expected, abs=1e-9)


def test_the_issue_s_degenerate_pairs_are_zero_by_both_functions():
    # rotated_iou_pairs gave 3.0 here (the hull of coincident corners), rotated_iou 0 only
    # because it clamped the intersection to the smaller area
    for theta_deg in (0.0, 30.0, 90.0):
        segment = np.array([[50.0, 50.0, 0.0, 10.0, theta_deg]])
        for first, second in ((segment, BOX[None]), (BOX[None], segment)):
            assert rotated_iou(first, second)[0, 0] == 0.0
            assert rotated_iou_pairs(first, second)[0] == 0.0
            assert intersection_area(first, second)[0, 0] == 0.0


def test_random_pairs_of_the_matrix_and_the_paired_form_agree_with_shapely():
    # the random pairs that gave Jaccard values up to 7e14: sides down to 0, many overlaps
    rng = np.random.default_rng(7)
    a = np.column_stack(
        [rng.uniform(0, 100, (300, 2)), rng.uniform(0, 40, (300, 2)), rng.uniform(-90, 90, 300)]
    )
    b = np.column_stack(
        [rng.uniform(0, 100, (300, 2)), rng.uniform(0, 40, (300, 2)), rng.uniform(-90, 90, 300)]
    )
    paired = rotated_iou_pairs(a, b)
    expected = np.array([_shapely_jaccard(ra, rb) for ra, rb in zip(a, b, strict=True)])
    assert (expected > 0).sum() > 20
    np.testing.assert_allclose(paired, expected, atol=JACCARD_TOLERANCE, rtol=0)
    np.testing.assert_allclose(np.diag(rotated_iou(a, b)), paired, atol=1e-12, rtol=0)
    assert paired.max() <= 1.0


@settings(max_examples=300, **DETERMINISTIC)
@given(
    st.tuples(
        coordinate_px,
        coordinate_px,
        st.floats(0.5, 120.0, allow_subnormal=False),
        st.floats(0.5, 120.0, allow_subnormal=False),
        angle_deg,
    )
)
def test_corners_round_trip_with_theta_wrapped(r):
    r = np.array(r)
    back = rectangles_from_corners(rectangle_corners(r[None]))[0]
    np.testing.assert_allclose(back[:4], r[:4], atol=1e-9, rtol=1e-12)
    assert -90.0 <= back[4] < 90.0
    assert angle_difference_deg(back[4], r[4]) == pytest.approx(0.0, abs=1e-9)


def test_wrap_of_a_hair_below_minus_90_is_minus_90_not_90():
    # np.mod(-1e-14, 180) rounds to 180.0: the wrap gave 90.0, outside [-90, 90)
    assert wrap_angle_deg(-90.0 - 1e-14) == -90.0
    np.testing.assert_array_equal(wrap_angle_deg(np.array([-90.0 - 1e-14, 270.0])), [-90.0, -90.0])


@settings(max_examples=300, **DETERMINISTIC)
@given(st.floats(-1e6, 1e6, allow_nan=False, allow_subnormal=False))
@example(-90.0 - 1e-14)
@example(90.0)
def test_wrap_angle_is_in_range_and_keeps_the_line(theta_deg):
    wrapped = wrap_angle_deg(theta_deg)
    assert -90.0 <= wrapped < 90.0
    # the same line: an integer number of half turns apart
    turns = (theta_deg - wrapped) / 180.0
    assert turns == pytest.approx(round(turns), abs=1e-9)
