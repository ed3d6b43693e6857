"""The paper's candidate selection (score > 0.5, Eq. estcenter, closest to the centre)."""

from __future__ import annotations

import numpy as np
import pytest

from simgrasp.grasp.selection import estimate_object_centre, select_grasp


def test_estimated_centre_is_the_midpoint_of_min_and_max():
    centres = np.array([[10.0, 40.0], [30.0, 0.0], [100.0, 20.0]])
    np.testing.assert_allclose(estimate_object_centre(centres), [55.0, 20.0])


def test_selects_the_candidate_closest_to_the_estimated_centre():
    rects = np.array(
        [
            [0.0, 0.0, 20, 10, 0.0],  # candidate, far corner
            [100.0, 100.0, 20, 10, 0.0],  # candidate, other corner
            [48.0, 52.0, 20, 10, 0.0],  # candidate, next to the centre (50, 50)
            [50.0, 50.0, 20, 10, 0.0],  # exactly at the centre but score below 0.5
        ]
    )
    scores = np.array([0.9, 0.8, 0.6, 0.4])
    assert select_grasp(rects, scores) == 2


def test_without_candidates_the_paper_rule_selects_nothing():
    rects = np.zeros((3, 5))
    assert select_grasp(rects, np.array([0.1, 0.45, 0.3])) is None


def test_the_ideal_protocol_falls_back_to_the_top1():
    rects = np.zeros((3, 5))
    assert select_grasp(rects, np.array([0.1, 0.45, 0.3]), top1_fallback=True) == 1


def test_no_rectangles_is_an_error():
    with pytest.raises(ValueError):
        select_grasp(np.zeros((0, 5)), np.zeros(0))
