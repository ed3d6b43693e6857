"""The clutter scene's judgement as a rule, at both sides of each threshold (the simulated
scenes of test_clutter_ending.py check it in the loop)."""

from __future__ import annotations

import pytest

from simgrasp.bench.clutter import failures_after, scene_ending


def test_a_cleared_table_ends_the_scene_whatever_the_failures():
    assert scene_ending(0, 0, 2) == "cleared"
    assert scene_ending(0, 5, 2) == "cleared"


@pytest.mark.parametrize(
    ("failures", "ending"), [(0, None), (1, None), (2, "failures"), (3, "failures")]
)
def test_two_failures_in_a_row_end_it_one_does_not(failures, ending):
    assert scene_ending(1, failures, 2) == ending
    assert scene_ending(4, failures, 2) == ending


def test_the_limit_is_the_configured_one():
    assert scene_ending(3, 2, 3) is None
    assert scene_ending(3, 3, 3) == "failures"


def test_a_success_starts_the_count_again_and_a_failure_adds_one():
    assert failures_after(1, True) == 0
    assert failures_after(0, True) == 0
    assert failures_after(1, False) == 2
    assert failures_after(0, False) == 1
