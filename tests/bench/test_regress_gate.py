"""``simgrasp regress`` as a CI gate, and runs over several calibration draws, end to end on
the real simulator: a baseline written by ``--update`` to a user's path and read back; a
pass (exit 0), a regression (exit 1) and anything else (exit 2); the verdict as JSON and
JUnit; a run whose trials are spread over two calibration draws; a clutter baseline judged
scene by scene."""

from __future__ import annotations

import json
from xml.etree import ElementTree

import pytest

from simgrasp.analysis.regression import Baseline, RegressionSpec, write_baseline
from simgrasp.cli.main import main

pytestmark = pytest.mark.sim


def test_a_baseline_written_to_a_user_path_gates_the_same_policy(tmp_path, capsys):
    baseline = tmp_path / "gate" / "oracle.json"
    update = ["regress", "--policy", "oracle", "--objects", "banana", "--trials", "2"]
    update += ["--update", "--baseline", str(baseline), "--out", str(tmp_path / "r1"), "--quiet"]
    assert main(update) == 0
    record = json.loads(baseline.read_text())
    assert record["spec"]["objects"] == "banana" and record["trials"] == 2
    assert [o[:2] for o in record["outcomes"]] == [["banana", 0], ["banana", 1]]
    verdict_json, junit = tmp_path / "v.json", tmp_path / "v.xml"
    check = ["regress", "--policy", "oracle", "--baseline", str(baseline), "--quiet"]
    check += ["--out", str(tmp_path / "r2"), "--json", str(verdict_json), "--junit", str(junit)]
    assert main(check) == 0
    assert "regression PASS" in capsys.readouterr().out
    verdict = json.loads(verdict_json.read_text())
    assert verdict["passed"] and verdict["losses"] == 0 and verdict["trials"] == 2
    assert ElementTree.parse(junit).getroot().get("failures") == "0"


def test_a_policy_that_loses_the_baseline_s_trials_fails_with_exit_1(tmp_path, capsys):
    spec = RegressionSpec(objects="banana", trials=5)
    baseline = tmp_path / "good.json"
    write_baseline(baseline, Baseline(spec, {("banana", t): True for t in range(5)}, "good"))
    argv = ["regress", "--policy", "tests.corner_policy:make_policy", "--baseline", str(baseline)]
    assert main([*argv, "--out", str(tmp_path / "run"), "--quiet"]) == 1
    line = capsys.readouterr().out
    assert "regression FAIL: 0 / 5" in line and "5 lost, 0 gained" in line
    assert "p = 0.0312" in line  # 1 / 2^5


def test_mistakes_are_one_line_and_exit_2(tmp_path, capsys):
    old = tmp_path / "old.json"
    old.write_text(json.dumps({"spec": {"policy": "x"}, "successes": 1, "trials": 2}))
    cases = [
        (["--update"], "--update writes a baseline: give --baseline PATH"),
        (["--trials", "3"], "--trials define a new trial list: use them with --update"),
        (["--baseline", str(old)], "holds no per-trial outcomes"),
    ]
    for extra, message in cases:
        assert main(["regress", "--policy", "oracle", *extra]) == 2
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1, err


def test_the_plan_prints_the_trials_a_drop_needs(capsys):
    assert main(["regress", "--plan", "--drop", "0.05", "--objects", "unseen"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("a drop of 5 points on 12 objects needs ")


def test_a_run_over_two_calibration_draws(tmp_path, capsys):
    out = tmp_path / "run"
    argv = ["run", "--policy", "pca", "--objects", "banana", "--trials", "2"]
    assert main([*argv, "--calibrations", "2", "--out", str(out), "--quiet"]) == 0
    rows = [
        [json.loads(line) for line in (out / f"draw-{d}" / "trials.jsonl").read_text().splitlines()]
        for d in (0, 1)
    ]
    assert [[(r["trial"], r["calibration_draw"]) for r in draw] for draw in rows] == [
        [(0, 0)],
        [(1, 1)],
    ]
    errors = [draw[0]["calibration_error_mm"] for draw in rows]
    assert errors[0] != errors[1]  # two draws of the marker noise
    summary = json.loads((out / "summary.json").read_text())
    assert summary["overall"]["trials"] == 2
    assert summary["calibration_draws"]["calibration_error_mm"] == errors
    assert "Over 2 calibration draws" in (out / "table.md").read_text()
    assert main(["report", str(out)]) == 0
    assert json.loads((out / "summary.json").read_text()) == summary
    assert main([*argv, "--calibrations", "3", "--out", str(tmp_path / "x")]) == 2
    assert "--calibrations 3 needs at least 3 trials per object" in capsys.readouterr().err


def test_draw_0_is_the_single_draw_and_other_draws_differ():
    from simgrasp.bench.protocol import get_protocol
    from simgrasp.bench.runner import protocol_calibration
    from simgrasp.bench.trial import TrialConfig

    config = TrialConfig(protocol=get_protocol("paper"))
    single = protocol_calibration(config, 11)
    first, second = protocol_calibration(config, 11, 0), protocol_calibration(config, 11, 1)
    assert (single.draw, first.draw, second.draw) == (None, 0, 1)
    assert first.error_m == single.error_m
    assert abs(second.error_m - single.error_m) > 1e-6


def test_a_clutter_baseline_gates_scene_by_scene(tmp_path, capsys):
    """Five real pile scenes: the corner policy (it clears nothing) passes against its own
    baseline, fails (exit 1) against the same scenes recorded as cleared, and a baseline of
    other scenes is exit 2."""
    baseline = tmp_path / "clutter" / "corner.json"
    policy = ["regress", "--policy", "tests.corner_policy:make_policy", "--quiet"]
    update = [*policy, "--update", "--protocol", "clutter", "--arrangement", "pile"]
    assert (
        main([*update, "--trials", "5", "--baseline", str(baseline), "--out", str(tmp_path / "u")])
        == 0
    )
    record = json.loads(baseline.read_text())
    assert record["spec"]["protocol"] == "clutter" and record["spec"]["arrangement"] == "pile"
    scenes = record["scenes"]
    assert len(scenes) == 5 and all(cleared == 0 for *_, cleared in scenes)
    assert all(attempts == 2 for *_, attempts, _ in scenes)  # two failures end a scene
    check = [*policy, "--baseline", str(baseline), "--junit", str(tmp_path / "j.xml")]
    assert main([*check, "--out", str(tmp_path / "same")]) == 0
    assert "regression PASS" in capsys.readouterr().out

    for scene in scenes:  # the same scenes, every object cleared
        scene[4] = len(scene[2])
    baseline.write_text(json.dumps(record))
    assert main([*check, "--out", str(tmp_path / "worse")]) == 1
    line = capsys.readouterr().out
    assert f"regression FAIL: 0 / {sum(len(s[2]) for s in scenes)} objects cleared" in line
    assert f"({len(scenes)} scenes lost, 0 gained, one-sided sign test p = " in line
    assert "change -100.0 points cleared per scene" in line
    assert ElementTree.parse(tmp_path / "j.xml").getroot().get("failures") == "1"

    scenes[0][2] = scenes[0][2][:-1]  # a scene whose objects came to rest otherwise
    baseline.write_text(json.dumps(record))
    assert main([*check, "--out", str(tmp_path / "other")]) == 2
    assert f"scene {scenes[0][0]} is not the baseline's" in capsys.readouterr().err


def test_an_arrangement_needs_the_clutter_protocol(tmp_path, capsys):
    argv = ["regress", "--policy", "pca", "--update", "--baseline", str(tmp_path / "b.json")]
    assert main([*argv, "--arrangement", "packed"]) == 2
    assert "--arrangement needs --protocol clutter (got paper)" in capsys.readouterr().err
    assert main(["regress", "--policy", "pca", "--arrangement", "packed"]) == 2
    assert "--arrangement define a new trial list" in capsys.readouterr().err
