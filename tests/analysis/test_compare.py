"""Paired comparison of policies: pairing by trial, McNemar on discordant pairs, verdicts."""

from __future__ import annotations

import json

import pytest
import trimesh

from simgrasp.analysis.compare import compare_runs
from simgrasp.analysis.record import TrialRecord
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
