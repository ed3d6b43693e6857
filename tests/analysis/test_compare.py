"""Paired comparison of policies: pairing by trial, McNemar on discordant pairs, verdicts,
and the difference the trial count can detect."""

from __future__ import annotations

import json

import pytest
import trimesh

from simgrasp.analysis.compare import compare_runs, format_comparison
from simgrasp.analysis.record import TrialRecord
from simgrasp.analysis.stats import minimum_detectable_difference
from simgrasp.cli.main import main


def _rows(outcomes: list[bool], category: str = "tools") -> list[TrialRecord]:
    return [
        TrialRecord(
            object="wrench",
            category=category,
            split="unseen",
            trial=i,
            seed=i,
            policy="p",
            depth_sensor="ideal",
            calibration_residual_mm=0.1,
            success=ok,
        )
        for i, ok in enumerate(outcomes)
    ]


def test_paired_outcomes_and_verdict():
    a = [True] * 12 + [False] * 8
    b = [True] * 2 + [False] * 10 + [True] * 1 + [False] * 7
    comparison = compare_runs({"A": _rows(a), "B": _rows(b)}, "unseen objects")
    pair = comparison["pairs"][0]
    assert (pair["only_a_succeeded"], pair["only_b_succeeded"]) == (10, 1)
    # exact two-sided binomial on 11 discordant pairs: 2 * (1 + 11) / 2^11
    assert pair["p_value"] == pytest.approx(2 * 12 / 2**11)
    assert pair["verdict"].startswith("A beats B on unseen objects, p = 0.0117")
    assert comparison["policies"]["A"]["successes"] == 12
    low, high = comparison["policies"]["B"]["wilson95"]
    assert low < 3 / 20 < high


def test_comparison_states_the_difference_it_can_detect():
    a = [True] * 12 + [False] * 8
    b = [True] * 3 + [False] * 17
    comparison = compare_runs({"A": _rows(a), "B": _rows(b)}, "unseen objects")
    # Pooled over both policies: (12 + 3) / 40 = 0.375; 20 paired trials per policy.
    assert comparison["pooled_success_rate"] == pytest.approx(0.375)
    expected = minimum_detectable_difference(20, 0.375, alpha=0.05, power=0.8)
    assert comparison["minimum_detectable_difference"] == pytest.approx(expected, abs=1e-4)
    last = format_comparison(comparison).splitlines()[-1]
    assert last == (
        f"with 20 trials per policy, a difference smaller than {100 * expected:.0f} points "
        "(at the pooled rate 38%) is unlikely to be detected (80% power, alpha 0.05)"
    )
    # Two trials cannot detect any difference at 80 % power: said so, not a number.
    tiny = compare_runs({"A": _rows([True, True]), "B": _rows([False, False])}, "x")
    assert tiny["minimum_detectable_difference"] is None
    assert "no difference is likely to be detected" in format_comparison(tiny)


def test_no_difference_and_mismatched_trials():
    same = compare_runs({"A": _rows([True, False]), "B": _rows([False, True])}, "x")
    assert "no significant difference" in same["pairs"][0]["verdict"]
    with pytest.raises(ValueError):
        compare_runs({"A": _rows([True]), "B": _rows([True, False])}, "x")


@pytest.mark.sim
def test_compare_command_runs_identical_trials(tmp_path, capsys):
    meshes = tmp_path / "meshes"
    meshes.mkdir()
    trimesh.creation.box(extents=(0.05, 0.06, 0.05)).export(meshes / "block.stl")
    out = tmp_path / "cmp"
    code = main(
        [
            "compare",
            "oracle",
            "pca",
            "--objects-dir",
            str(meshes),
            "--trials",
            "2",
            "--out",
            str(out),
            "--quiet",
        ]
    )
    assert code == 0
    comparison = json.loads((out / "compare.json").read_text())
    assert comparison["trials"] == 2 and set(comparison["policies"]) == {"oracle", "pca"}
    seeds = [
        [json.loads(line)["seed"] for line in (out / p / "trials.jsonl").read_text().splitlines()]
        for p in ("oracle", "pca")
    ]
    assert seeds[0] == seeds[1]
    assert "oracle" in capsys.readouterr().out
