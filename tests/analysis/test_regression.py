"""The regression gate's files and figures: a baseline written to a user's path and read back,
the first-format baselines refused with the command that rewrites them, the paired change and
its interval, the trial plan, and the JUnit report."""

from __future__ import annotations

import json
from xml.etree import ElementTree

import pytest

from simgrasp.analysis.regression import (
    Baseline,
    RegressionSpec,
    judge,
    plan_trials,
    read_baseline,
    write_baseline,
    write_junit,
)
from simgrasp.analysis.stats import sign_test_power
from simgrasp.errors import UserError


def _outcomes(successes: list[bool]) -> dict[tuple[str, int], bool]:
    return {(f"object_{i // 4}", i % 4): ok for i, ok in enumerate(successes)}


def test_a_baseline_round_trips_through_a_user_path(tmp_path):
    path = tmp_path / "gates" / "mine.json"  # a folder that does not exist yet
    spec = RegressionSpec(objects="unseen", trials=4, seed=3, protocol="paper", calibrations=2)
    written = Baseline(spec, _outcomes([True, False] * 6), "mine", "mine=runs/a.pt", "ab" * 32)
    write_baseline(path, written)
    assert read_baseline(path) == written
    record = json.loads(path.read_text())
    assert record["successes"] == 6 and record["trials"] == 12
    assert record["outcomes"][0] == ["object_0", 0, True]


def test_a_first_format_baseline_is_refused_with_the_command_that_rewrites_it(tmp_path):
    path = tmp_path / "default.json"
    path.write_text(json.dumps({"spec": {"policy": "default"}, "successes": 42, "trials": 48}))
    with pytest.raises(UserError, match="holds no per-trial outcomes.*--update"):
        read_baseline(path)
    with pytest.raises(UserError, match="no baseline at"):
        read_baseline(tmp_path / "missing.json")
    (tmp_path / "torn.json").write_text('{"format": ')
    with pytest.raises(UserError, match="cannot read the baseline"):
        read_baseline(tmp_path / "torn.json")


def test_the_verdict_states_the_paired_change_and_its_interval():
    baseline = _outcomes([True] * 36 + [False] * 4)
    candidate = dict(baseline)
    for key in list(baseline)[:6]:  # six losses, one gain
        candidate[key] = False
    candidate[list(baseline)[-1]] = True
    verdict = judge(candidate, baseline)
    assert (verdict.losses, verdict.gains, verdict.trials) == (6, 1, 40)
    assert verdict.change == pytest.approx(-5 / 40)
    # Agresti–Min by hand: b = 1.5, c = 6.5, n = 42.
    b, c, n = 1.5, 6.5, 42.0
    half = 1.959964 * ((b + c) - (b - c) ** 2 / n) ** 0.5 / n
    assert verdict.change_interval == pytest.approx(((b - c) / n - half, (b - c) / n + half), 1e-5)
    assert "6 lost, 1 gained" in verdict.line() and "FAIL" not in verdict.line()  # p = 0.0625
    assert verdict.to_dict()["lost"][0] == ["object_0", 0]


def test_the_plan_is_the_fewest_trials_with_the_power():
    per_object = plan_trials(0.05, 24, alpha=0.05, flip_rate=0.01)
    assert per_object is not None
    assert sign_test_power(24 * per_object, 0.05, 0.01, 0.05) >= 0.8
    assert sign_test_power(24 * (per_object - 1), 0.05, 0.01, 0.05) < 0.8
    # A larger disagreement between equal policies needs more trials for the same drop.
    assert plan_trials(0.05, 24, alpha=0.05, flip_rate=0.05) > per_object


def test_the_junit_report_fails_a_regression(tmp_path):
    baseline = _outcomes([True] * 8)
    failing = judge(_outcomes([False] * 8), baseline)
    write_junit(tmp_path / "r.xml", failing, "default against default.json")
    suite = ElementTree.parse(tmp_path / "r.xml").getroot()
    assert suite.get("tests") == "1" and suite.get("failures") == "1"
    assert suite.find("testcase/failure").text == failing.line()
    passing = judge(dict(baseline), baseline)
    write_junit(tmp_path / "p.xml", passing, "default")
    assert ElementTree.parse(tmp_path / "p.xml").getroot().find("testcase/failure") is None
