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


def _rows(
    outcomes: list[bool], category: str = "tools", draws: int = 1, seed_offset: int = 0
) -> list[TrialRecord]:
    return [
        TrialRecord(
            object="wrench" if i % 2 else "hammer",
            category=category,
            split="unseen",
            trial=i,
            seed=i + seed_offset,
            policy="p",
            depth_sensor="ideal",
            calibration_residual_mm=0.1,
            calibration_draw=i % draws if draws > 1 else None,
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
    lines = format_comparison(comparison).splitlines()
    assert lines[lines.index("Per object:") - 2] == (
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
    assert (out / "compare.png").stat().st_size > 0


def test_per_object_rates_and_the_trials_that_disagree():
    a = [True, True, False, True]  # hammer: trials 0, 2; wrench: 1, 3
    b = [True, False, False, False]
    comparison = compare_runs({"A": _rows(a), "B": _rows(b)}, "x")
    assert comparison["policies"]["B"]["objects"]["wrench"]["successes"] == 0
    assert comparison["policies"]["A"]["objects"]["hammer"]["trials"] == 2
    disagreeing = [(d["object"], d["trial"]) for d in comparison["disagreements"]]
    assert disagreeing == [("wrench", 1), ("wrench", 3)]
    assert comparison["disagreements"][0]["outcomes"]["B"] == {"success": False, "failure": None}
    text = format_comparison(comparison)
    assert "| wrench | 2 / 2 | 0 / 2 |" in text
    assert "| wrench | 1 | 0 | success | None |" in text


def test_pairs_are_counted_per_calibration_draw_and_their_signs_compared():
    # Draw 0 (even trials): only A succeeds on 3, only B on 0; draw 1 (odd): 0 and 2.
    a = [True, False, True, False, True, True, False, False]
    b = [False, True, False, True, False, True, False, False]
    pair = compare_runs({"A": _rows(a, draws=2), "B": _rows(b, draws=2)}, "x")["pairs"][0]
    assert pair["draws"] == [
        {"draw": 0, "only_a": 3, "only_b": 0},
        {"draw": 1, "only_a": 0, "only_b": 2},
    ]
    assert (pair["only_a_succeeded"], pair["only_b_succeeded"]) == (3, 2)
    assert pair["draws_agreeing_on_sign"] == 1


def test_rows_of_other_seeds_are_not_paired():
    with pytest.raises(ValueError, match="ran with other inputs"):
        compare_runs({"A": _rows([True, False]), "B": _rows([True, False], seed_offset=5)}, "x")


def test_disagreeing_trials_link_each_policy_s_media_in_its_draw_folder():
    from dataclasses import replace

    a = [True, False, True, False]
    b = [False, False, True, False]
    with_media = {
        name: [replace(r, media=f"media/{r.object}_{r.trial:03d}") for r in _rows(o, draws=2)]
        for name, o in (("A", a), ("B", b))
    }
    (trial,) = compare_runs(with_media, "x")["disagreements"]
    assert (trial["object"], trial["trial"], trial["draw"]) == ("hammer", 0, 0)
    assert trial["outcomes"]["A"]["media"] == "A/draw-0/media/hammer_000"
    assert trial["outcomes"]["B"] == {
        "success": False, "failure": None, "media": "B/draw-0/media/hammer_000"
    }  # fmt: skip
    text = format_comparison(compare_runs(with_media, "x"))
    assert "| hammer | 0 | 0 | [success](A/draw-0/media/hammer_000.png) |" in text
