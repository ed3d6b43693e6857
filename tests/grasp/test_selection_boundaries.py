"""The candidate rule at its edge: a score of exactly 0.5 is no candidate, the next float
above is; the object centre is estimated from the candidates only; ties keep their order."""

from __future__ import annotations

import numpy as np
import pytest

from simgrasp.grasp.selection import (
    CANDIDATE_SCORE,
    centre_order,
    estimate_object_centre,
    select_grasp,
)

JUST_ABOVE = float(np.nextafter(0.5, 1.0))


def _row(x: float, y: float) -> list[float]:
    return [x, y, 20.0, 10.0, 0.0]


def test_the_threshold_is_the_papers():
    assert CANDIDATE_SCORE == 0.5


def test_a_score_of_exactly_one_half_is_no_candidate_and_the_next_float_is():
    rects = np.array([_row(0.0, 0.0), _row(50.0, 50.0)])
    assert select_grasp(rects, np.array([0.5, 0.5])) is None
    assert select_grasp(rects, np.array([0.5, JUST_ABOVE])) == 1
    assert select_grasp(rects, np.array([JUST_ABOVE, 0.5])) == 0


def test_the_threshold_argument_is_strict_too():
    rects = np.array([_row(0.0, 0.0), _row(50.0, 50.0)])
    assert select_grasp(rects, np.array([0.7, 0.2]), threshold=0.7) is None
    assert select_grasp(rects, np.array([0.7, 0.2]), threshold=0.7 - 1e-12) == 0


def test_the_centre_is_estimated_from_the_candidates_only():
    # candidates at x = 0, 40, 100 (centre 50): the one at 40 is nearest; a non-candidate at
    # x = 300 would move the centre to 150 and pick x = 100 instead
    rects = np.array([_row(0.0, 0.0), _row(40.0, 0.0), _row(100.0, 0.0), _row(300.0, 0.0)])
    scores = np.array([0.9, 0.6, 0.8, 0.5])
    assert select_grasp(rects, scores) == 1
    scores_all = np.array([0.9, 0.6, 0.8, JUST_ABOVE])
    assert select_grasp(rects, scores_all) == 2  # now x = 300 counts: centre 150


def test_the_centre_is_the_midpoint_of_the_extremes_not_the_mean():
    centres = np.array([[0.0, 0.0], [10.0, 0.0], [12.0, 30.0], [100.0, 10.0]])
    np.testing.assert_array_equal(estimate_object_centre(centres), [50.0, 15.0])  # mean: 30.5


def test_equally_near_candidates_keep_their_order():
    rects = np.array([_row(0.0, 0.0), _row(40.0, 0.0), _row(60.0, 0.0), _row(100.0, 0.0)])
    np.testing.assert_array_equal(centre_order(rects), [1, 2, 0, 3])
    assert select_grasp(rects, np.full(4, 0.9)) == 1


@pytest.mark.parametrize("fallback", [False, True])
def test_without_candidates_the_fallback_decides(fallback):
    rects = np.array([_row(0.0, 0.0), _row(50.0, 50.0), _row(9.0, 9.0)])
    scores = np.array([0.3, 0.5, 0.1])
    assert select_grasp(rects, scores, top1_fallback=fallback) == (1 if fallback else None)
    # with a candidate the fallback changes nothing
    scores[2] = 0.51
    assert select_grasp(rects, scores, top1_fallback=fallback) == 2
