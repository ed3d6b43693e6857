"""Table I's columns on generated bars: the two angle conventions and the iteration time."""

from __future__ import annotations

import numpy as np
import pytest

from simgrasp.data import CornellDataset, write_bar_dataset
from simgrasp.experiments.bench_matching import format_matching_table, matching_table


@pytest.fixture(scope="module")
def table(tmp_path_factory):
    root = tmp_path_factory.mktemp("bars")
    write_bar_dataset(root, 16, np.random.default_rng(0), num_objects=4)
    return matching_table(CornellDataset(root), [4], ["c4"], 8, 6, 0, iteration_batches=1)


def test_angle_matching_keeps_every_positive_within_its_bin(table):
    angle = next(s for s in table if s.matcher == "angle")
    assert 0.0 < angle.mean_angle_difference_deg <= 90.0 / 4
    assert angle.positives_per_image > 0


def test_the_stored_convention_is_never_below_the_wrapped_one(table):
    for stats in table:
        assert stats.mean_angle_difference_as_stored_deg >= stats.mean_angle_difference_deg
        assert stats.mean_angle_difference_as_stored_deg < 180.0


def test_an_iteration_costs_more_than_its_matching(table):
    for stats in table:
        assert stats.iteration_s > stats.match_ms / 1e3 > 0.0
    text = format_matching_table(table)
    assert "t_iter s (JM/AM)" in text and "dAng as stored (JM/AM)" in text
