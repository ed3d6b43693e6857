"""Clutter comparisons paired by scene: percent cleared per scene, the paired difference with
its bootstrap interval and Wilcoxon test against scipy's, and scenes that differ refused."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import wilcoxon

from simgrasp.analysis.clutter_compare import (
    compare_clutter_runs,
    detectable_mean_difference,
    find_pair,
    format_clutter_comparison,
    paired_bootstrap_interval,
    scene_outcomes,
)
from simgrasp.analysis.record import TrialRecord

OBJECTS = ("apple", "spoon", "cup", "banana")


def _attempts(scene: str, successes: list[bool], on_table=OBJECTS) -> list[TrialRecord]:
    return [
        TrialRecord(
            object=on_table[i % len(on_table)],
            category="fruits",
            split="familiar",
            trial=i,
            seed=7,
            policy="p",
            depth_sensor="kinect",
            calibration_residual_mm=0.2,
            protocol="clutter",
            success=ok,
            scene={"id": scene, "attempt": i, "objects": list(OBJECTS), "on_table": list(on_table)},
        )
        for i, ok in enumerate(successes)
    ]


def _run(per_scene: list[list[bool]]) -> list[TrialRecord]:
    return [row for i, s in enumerate(per_scene) for row in _attempts(f"pile-{i:03d}", s)]


A = [[True] * 4, [True, True, False, True, True], [True, False, False], [True] * 4]
B = [[True, False, False], [True, False, False], [False, False], [True, True, False, False]]


def test_scene_outcomes_count_what_was_cleared():
    outcome = scene_outcomes(_run(A))["pile-001"]
    assert (outcome.attempts, outcome.successes, outcome.percent_cleared) == (5, 4, 100.0)
    assert scene_outcomes(_run(B))["pile-002"].percent_cleared == 0.0


def test_the_pair_is_tested_scene_by_scene():
    comparison = compare_clutter_runs({"A": _run(A), "B": _run(B)}, "pile")
    differences = [100 - 25, 100 - 25, 25 - 0, 100 - 50]
    pair = comparison["pairs"][0]
    assert pair["mean_difference_percent_cleared"] == pytest.approx(np.mean(differences))
    assert pair["wilcoxon_p"] == pytest.approx(wilcoxon(differences).pvalue)
    assert (pair["scenes_a_cleared_more"], pair["scenes_b_cleared_more"]) == (4, 0)
    low, high = pair["bootstrap95"]
    assert min(differences) <= low <= np.mean(differences) <= high <= max(differences)
    sd = np.std(differences, ddof=1)
    assert pair["detectable_mean_difference"] == pytest.approx((1.959964 + 0.841621) * sd / 2, 1e-5)
    a = comparison["policies"]["A"]
    assert (a["attempts"], a["successes"], a["cleared"], a["objects"]) == (16, 13, 13, 16)
    text = format_clutter_comparison(comparison)
    assert f"A - B: {np.mean(differences):+.1f} points cleared per scene" in text


def test_a_pair_found_in_the_other_order_is_the_comparison_made_in_that_order():
    forward = compare_clutter_runs({"A": _run(A), "B": _run(B)}, "pile")
    backward = compare_clutter_runs({"B": _run(B), "A": _run(A)}, "pile")
    found = find_pair(forward, "B", "A")
    made = backward["pairs"][0]
    assert (found["a"], found["b"]) == ("B", "A") == (made["a"], made["b"])
    for key in ("mean_difference_percent_cleared", "wilcoxon_p", "detectable_mean_difference"):
        assert found[key] == pytest.approx(made[key])
    np.testing.assert_allclose(found["bootstrap95"], made["bootstrap95"], atol=1e-4)
    for key in ("scenes_a_cleared_more", "scenes_b_cleared_more"):
        assert found[key] == made[key]
    assert find_pair(forward, "A", "B") == forward["pairs"][0]
    with pytest.raises(KeyError, match="does not compare A and C"):
        find_pair(forward, "A", "C")


def test_the_bootstrap_of_a_constant_difference_is_that_difference():
    assert paired_bootstrap_interval([10.0] * 6) == (10.0, 10.0)
    assert detectable_mean_difference(5.0, 1) is None


def test_scenes_that_differ_are_not_paired():
    other = _attempts("pile-000", [True], on_table=("apple", "spoon"))
    with pytest.raises(ValueError, match="scene pile-000 was not the same"):
        compare_clutter_runs({"A": _run(A[:1]), "B": other}, "pile")
    with pytest.raises(ValueError, match="ran other scenes"):
        compare_clutter_runs({"A": _run(A), "B": _run(B[:2])}, "pile")
