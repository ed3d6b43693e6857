"""The clutter regression gate on synthetic scene outcomes with a known answer: scenes lost
and gained, the exact one-sided sign test (by hand), the mean change in percent cleared and
its interval, the threshold of losses that fails the gate, the edges of alpha, the scenes
refused when they are not the baseline's, and a clutter baseline's file round trip."""

from __future__ import annotations

import json
from math import comb

import numpy as np
import pytest

from simgrasp.analysis.clutter_compare import SceneOutcome
from simgrasp.analysis.clutter_regression import judge_scenes
from simgrasp.analysis.regression import Baseline, RegressionSpec, read_baseline, write_baseline
from simgrasp.errors import UserError

OBJECTS = ("apple", "banana", "cup", "mug", "spoon")


def _scenes(cleared: list[int], on_table: int = 4) -> dict[str, SceneOutcome]:
    """Scenes ``pile-000...`` of ``on_table`` objects each, clearing ``cleared[i]`` of them."""
    return {
        f"pile-{i:03d}": SceneOutcome(OBJECTS, OBJECTS[:on_table], on_table + 1, c)
        for i, c in enumerate(cleared)
    }


def _tail(losses: int, changed: int) -> float:
    """P(X >= losses), X ~ Binomial(changed, 1/2), by counting."""
    return sum(comb(changed, k) for k in range(losses, changed + 1)) / 2**changed


def test_scenes_cleared_less_and_more_are_the_losses_and_the_gains():
    baseline = _scenes([4, 4, 4, 4, 4, 4, 4, 4, 3, 2, 1, 4])
    candidate = _scenes([2, 3, 0, 3, 1, 3, 2, 3, 4, 2, 1, 4])  # 8 fewer, 1 more, 3 equal
    verdict = judge_scenes(candidate, baseline, alpha=0.05)
    assert (verdict.scenes, verdict.losses, verdict.gains) == (12, 8, 1)
    assert verdict.lost == [f"pile-{i:03d}" for i in range(8)]
    assert (verdict.objects, verdict.cleared, verdict.baseline_cleared) == (48, 28, 42)
    assert verdict.p_value == pytest.approx(_tail(8, 9)) == pytest.approx(10 / 512)
    assert not verdict.passed and "regression FAIL" in verdict.line()
    assert verdict.losses_to_fail == 8  # P(X >= 7 | 9) = 46 / 512 > 0.05 >= 10 / 512
    assert "of the 9 scenes that changed, 8 lost fail the gate" in verdict.line()
    differences = 25.0 * (np.array([2, 3, 0, 3, 1, 3, 2, 3, 4, 2, 1, 4]) -
                          np.array([4, 4, 4, 4, 4, 4, 4, 4, 3, 2, 1, 4]))  # fmt: skip
    assert verdict.change == pytest.approx(differences.mean())  # -29.2 points
    assert f"change {differences.mean():+.1f} points cleared per scene" in verdict.line()
    low, high = verdict.change_interval
    assert differences.min() <= low < verdict.change < high <= differences.max()
    assert high < 0  # every resample of these scenes loses on the mean
    assert verdict.to_dict()["change_interval"] == [low, high]


def test_the_same_losses_pass_at_a_stricter_alpha():
    baseline = _scenes([4] * 9)
    candidate = _scenes([3] * 8 + [4])
    assert judge_scenes(candidate, baseline, alpha=0.05).passed is False  # p = 1 / 256
    assert judge_scenes(candidate, baseline, alpha=0.001).passed is True
    assert judge_scenes(candidate, baseline, alpha=0.001).losses_to_fail == 9  # 9 not there


def test_a_p_value_equal_to_alpha_fails_and_just_above_passes():
    baseline, candidate = _scenes([3] * 5), _scenes([2] * 5)  # 5 of 5 lost: p = 2^-5
    assert judge_scenes(candidate, baseline, alpha=2**-5).passed is False
    assert judge_scenes(candidate, baseline, alpha=2**-5 * 0.999).passed is True


def test_an_unchanged_candidate_passes_and_too_few_changes_cannot_fail():
    baseline = _scenes([4, 3, 2, 1])
    same = judge_scenes(baseline, baseline, alpha=0.05)
    assert same.passed and (same.losses, same.gains, same.p_value) == (0, 0, 1.0)
    assert same.line().startswith("regression PASS: 10 / 16 objects cleared against the ")
    assert same.change == 0.0 and same.change_interval == (0.0, 0.0)
    four_lost = judge_scenes(_scenes([3, 2, 1, 0]), baseline, alpha=0.05)
    assert four_lost.passed and four_lost.p_value == pytest.approx(1 / 16)
    assert four_lost.losses_to_fail == 5
    assert "too few of the scenes changed (4) for any loss to fail" in four_lost.line()


def test_the_threshold_is_stated_when_it_equals_the_scenes_that_changed():
    verdict = judge_scenes(_scenes([2] * 5), _scenes([3] * 5), alpha=0.05)  # 5 of 5: p = 1/32
    assert verdict.losses_to_fail == 5 and not verdict.passed
    assert "of the 5 scenes that changed, 5 lost fail the gate" in verdict.line()


def test_percent_cleared_weighs_each_scene_by_its_own_objects():
    baseline = {
        "a": SceneOutcome(OBJECTS, OBJECTS[:2], 2, 2),  # a scene of 2: one lost is 50 points
        "b": SceneOutcome(OBJECTS, OBJECTS, 5, 5),  # a scene of 5: one lost is 20 points
    }
    candidate = {
        "a": SceneOutcome(OBJECTS, OBJECTS[:2], 3, 1),
        "b": SceneOutcome(OBJECTS, OBJECTS, 6, 4),
    }
    assert judge_scenes(candidate, baseline, alpha=0.05).change == pytest.approx(-35.0)


def test_other_scenes_are_refused_naming_the_first_three():
    baseline = _scenes([4] * 5)
    ids = [f"pile-{i:03d}" for i in range(5)]
    with pytest.raises(UserError) as missing:
        judge_scenes({}, baseline, alpha=0.05)
    assert str(missing.value) == (
        f"the run's scenes are not the baseline's (missing {ids[:3]}, extra []); run "
        "regress with the baseline's scene list"
    )
    extra = {**baseline, **{f"pile-{i:03d}": baseline["pile-000"] for i in range(5, 10)}}
    with pytest.raises(
        UserError, match=r"\(missing \[\], extra \['pile-005', 'pile-006', 'pile-007'\]\)"
    ):
        judge_scenes(extra, baseline, alpha=0.05)
    moved = dict(baseline)
    moved["pile-001"] = SceneOutcome(OBJECTS, OBJECTS[:3], 3, 3)  # an object did not settle
    with pytest.raises(UserError) as other:
        judge_scenes(moved, baseline, alpha=0.05)
    assert str(other.value) == (
        "scene pile-001 is not the baseline's (objects at rest ['apple', 'banana', 'cup'] "
        "against ['apple', 'banana', 'cup', 'mug']): the world or the scene list changed; "
        "rewrite the baseline with --update"
    )
    with pytest.raises(UserError) as empty:
        judge_scenes({}, {}, alpha=0.05)
    assert str(empty.value) == (
        "the baseline holds no clutter scene (each of its list was skipped): nothing to gate "
        "on; rewrite it with --update and more --trials"
    )


def test_a_clutter_baseline_round_trips_scene_by_scene(tmp_path):
    spec = RegressionSpec(trials=3, seed=2, protocol="clutter", arrangement="packed")
    written = Baseline(spec, {}, "default", "policies/default.pt", "cd" * 32, _scenes([4, 1, 0]))
    path = tmp_path / "clutter" / "packed.json"
    write_baseline(path, written)
    assert read_baseline(path) == written
    record = json.loads(path.read_text())
    assert record["summary"] == "5 / 12 objects cleared on 3 scenes"
    assert record["scenes"][1] == ["pile-001", list(OBJECTS), list(OBJECTS[:4]), 5, 1]
    assert "outcomes" not in record
