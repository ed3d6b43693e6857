"""Runs that differ only in seed: per-seed rates, mean and sd against numpy, the table, and
``simgrasp report DIR DIR ...`` refusing runs that differ in more than their seed."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from simgrasp.analysis.record import TrialRecord
from simgrasp.analysis.report import summarize
from simgrasp.analysis.seeds import format_seed_table, run_seed, summarize_seeds
from simgrasp.cli.main import main

#: (object, category, split) of the made-up runs.
OBJECTS = [
    ("banana", "fruits", "familiar"),
    ("scissors", "tools", "familiar"),
    ("wrench", "tools", "unseen"),
]


def _run(successes: dict[str, int], trials: int = 10, policy: str = "p") -> list[TrialRecord]:
    """Rows of one run: ``successes[object]`` of ``trials`` trials succeed per object."""
    return [
        TrialRecord(
            object=name,
            category=category,
            split=split,
            trial=i,
            seed=i,
            policy=policy,
            depth_sensor="ideal",
            calibration_residual_mm=0.1,
            success=i < successes[name],
        )
        for name, category, split in OBJECTS
        for i in range(trials)
    ]


#: Successes per object of the runs with seeds 0, 1, 2 (10 trials each).
SEED_SUCCESSES = [
    {"banana": 9, "scissors": 6, "wrench": 8},
    {"banana": 10, "scissors": 7, "wrench": 5},
    {"banana": 8, "scissors": 9, "wrench": 7},
]


def test_seed_rates_mean_and_sd_match_numpy():
    result = summarize_seeds([summarize(_run(s)) for s in SEED_SUCCESSES], [0, 1, 2])
    assert result["seeds"] == [0, 1, 2]
    tools = result["splits"]["familiar"]["categories"]["tools"]
    rates = np.array([s["scissors"] for s in SEED_SUCCESSES]) / 10
    assert tools["success_rates"] == pytest.approx(rates)
    assert tools["mean"] == pytest.approx(np.mean(rates))
    assert tools["sd"] == pytest.approx(np.std(rates, ddof=1))
    familiar = np.array([s["banana"] + s["scissors"] for s in SEED_SUCCESSES]) / 20
    assert result["splits"]["familiar"]["sd"] == pytest.approx(np.std(familiar, ddof=1))
    overall = np.array([sum(s.values()) for s in SEED_SUCCESSES]) / 30
    assert result["overall"]["mean"] == pytest.approx(np.mean(overall))
    assert result["overall"]["sd"] == pytest.approx(np.std(overall, ddof=1))


def test_one_seed_has_no_sd_and_bad_input_is_refused():
    result = summarize_seeds([summarize(_run(SEED_SUCCESSES[0]))], [7])
    assert result["overall"]["sd"] is None
    assert "| **Overall** | 77% | 77% (one seed) |" in format_seed_table(result)
    summary = summarize(_run(SEED_SUCCESSES[0]))
    with pytest.raises(ValueError, match="one seed per summary"):
        summarize_seeds([summary], [0, 1])
    with pytest.raises(ValueError, match="seeds must differ"):
        summarize_seeds([summary, summary], [0, 0])


def test_seed_table_rows_in_whole_percent():
    result = summarize_seeds([summarize(_run(s)) for s in SEED_SUCCESSES], [0, 1, 2])
    lines = format_seed_table(result).splitlines()
    assert lines[0] == "| Success | seed 0 | seed 1 | seed 2 | mean ± sd |"
    # tools: 60, 70, 90 % -> mean 73.3, sd sqrt(((-13.3)^2 + (-3.3)^2 + 16.7^2) / 2) = 15.3
    assert "| Familiar: Tools | 60% | 70% | 90% | 73 ± 15% |" in lines
    # unseen total (wrench): 80, 50, 70 % -> mean 66.7, sd 15.3
    assert "| **Unseen total** | 80% | 50% | 70% | 67 ± 15% |" in lines
    assert lines[-1].startswith("| **Overall** | 77% | 73% | 80% |")


def _write_run(folder: Path, rows: list[TrialRecord], seed: int | None) -> Path:
    folder.mkdir(parents=True)
    (folder / "trials.jsonl").write_text("".join(json.dumps(r.to_json()) + "\n" for r in rows))
    if seed is not None:  # the inputs a real run.json holds that rows are checked against
        inputs = {
            "seed": seed,
            "trials": [[r.object, r.trial, r.seed] for r in rows],
            "policy": {"name": rows[0].policy},
        }
        (folder / "run.json").write_text(json.dumps({"format": 1, "inputs": inputs}))
    return folder


def test_run_seed_from_run_json_else_the_folder_name(tmp_path):
    assert run_seed(_write_run(tmp_path / "a", _run(SEED_SUCCESSES[0]), 4)) == 4
    assert run_seed(_write_run(tmp_path / "old-s9", _run(SEED_SUCCESSES[0]), None)) == "old-s9"


def test_report_of_several_seeds_prints_and_writes_the_seed_table(tmp_path, capsys):
    dirs = [
        str(_write_run(tmp_path / f"s{seed}", _run(s), seed))
        for seed, s in enumerate(SEED_SUCCESSES)
    ]
    out = tmp_path / "seeds.json"
    assert main(["report", *dirs, "--seeds-json", str(out)]) == 0
    written = json.loads(out.read_text())
    expected = summarize_seeds([summarize(_run(s)) for s in SEED_SUCCESSES], [0, 1, 2])
    assert written == json.loads(json.dumps(expected))
    printed = capsys.readouterr().out
    totals = [line for line in printed.splitlines() if line.startswith("| Total |")]
    assert len(totals) == 3  # each folder's own table, as with one folder
    assert printed.endswith(format_seed_table(expected))
    assert all((Path(d) / "summary.json").is_file() for d in dirs)


def test_report_refuses_runs_that_differ_in_more_than_seed(tmp_path, capsys):
    first = str(_write_run(tmp_path / "a", _run(SEED_SUCCESSES[0]), 0))
    other_policy = str(_write_run(tmp_path / "b", _run(SEED_SUCCESSES[1], policy="q"), 1))
    assert main(["report", first, other_policy]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "differ in policy" in err[0] and "q" in err[0]
    fewer = [r for r in _run(SEED_SUCCESSES[1]) if r.object != "wrench"]
    other_objects = str(_write_run(tmp_path / "c", fewer, 1))
    assert main(["report", first, other_objects]) == 2
    err = capsys.readouterr().err.strip()
    assert "differ in objects" in err and "only" in err and "wrench" in err
    shorter = str(_write_run(tmp_path / "d", _run(SEED_SUCCESSES[1], trials=5), 1))
    assert main(["report", first, shorter]) == 2
    assert "differ in trial count" in capsys.readouterr().err
    same_seed = str(_write_run(tmp_path / "e", _run(SEED_SUCCESSES[1]), 0))
    assert main(["report", first, same_seed]) == 2
    assert "both have seed 0" in capsys.readouterr().err
    assert not (tmp_path / "a" / "summary.json").exists()  # refused before writing anything
