"""Rates over calibration draws: each draw's rate beside its calibration error, the pooled
rate with Student's t over the draws, mean ± sd, and a run folder of several draws read
back as one list of rows."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.stats import t as student_t

from simgrasp.analysis.draws import (
    draw_folder,
    draw_folders,
    format_draws,
    read_run,
    summarize_draws,
    write_pooled_report,
)
from simgrasp.analysis.record import TrialRecord
from simgrasp.analysis.report import write_report


def _rows(successes_per_draw: list[int], trials_per_draw: int, split: str = "familiar"):
    rows = []
    for draw, successes in enumerate(successes_per_draw):
        for i in range(trials_per_draw):
            rows.append(
                TrialRecord(
                    object=f"o{i % 3}",
                    category="fruits",
                    split=split,
                    trial=draw + len(successes_per_draw) * (i // 3),
                    seed=i,
                    policy="p",
                    depth_sensor="kinect",
                    calibration_residual_mm=0.2,
                    calibration_error_mm=0.5 + draw,
                    calibration_draw=draw,
                    success=i < successes,
                )
            )
    return rows


def test_each_draw_and_the_interval_over_draws():
    successes = [10, 7, 9, 12, 8]  # of 12 trials per draw
    summary = summarize_draws(_rows(successes, 12))
    assert summary["draws"] == 5
    assert summary["calibration_error_mm"] == [0.5, 1.5, 2.5, 3.5, 4.5]
    overall = summary["overall"]
    rates = np.array(successes) / 12
    assert overall["draw_rates"] == pytest.approx(list(rates), abs=1e-6)
    assert (overall["successes"], overall["trials"]) == (46, 60)
    assert overall["draw_sd"] == pytest.approx(np.std(rates, ddof=1), abs=1e-6)
    half = student_t.ppf(0.975, 4) * np.std(rates, ddof=1) / math.sqrt(5)
    assert overall["interval95"] == pytest.approx([rates.mean() - half, rates.mean() + half], 1e-5)
    assert overall["interval"] == "draws_t"
    table = format_draws(summary)
    assert "Over 5 calibration draws (errors 0.50 1.50 2.50 3.50 4.50 mm)" in table
    assert "| all | 46 / 60 | 76.7 % |" in table


def test_one_draw_falls_back_to_wilson_and_says_so():
    summary = summarize_draws([r for r in _rows([9], 12)])
    assert summary["overall"]["interval"] == "wilson"
    assert "One calibration draw" in format_draws(summary)


def test_a_run_folder_of_draws_is_found_in_order(tmp_path):
    rows = _rows([3, 2], 3)
    for draw in (0, 1):
        folder = draw_folder(tmp_path, draw)
        folder.mkdir()
        mine = [r for r in rows if r.calibration_draw == draw]
        (folder / "trials.jsonl").write_text("".join(json.dumps(r.to_json()) + "\n" for r in mine))
        write_report(folder, mine)
    assert draw_folders(tmp_path) == [tmp_path / "draw-0", tmp_path / "draw-1"]
    assert draw_folders(tmp_path / "draw-0") == []
    assert read_run(tmp_path) == rows
    pooled = write_pooled_report(tmp_path)
    assert pooled["overall"]["successes"] == 5
    assert pooled["calibration_draws"]["overall"]["draw_rates"] == [1.0, pytest.approx(2 / 3)]
    assert "Over 2 calibration draws" in (tmp_path / "table.md").read_text()
    assert json.loads((tmp_path / "draws.json").read_text())["draws"] == 2


def test_success_is_plotted_against_each_draw_s_calibration_error(tmp_path):
    import matplotlib.image

    from simgrasp.analysis.plots import plot_success_against_calibration

    draws = summarize_draws(_rows([10, 7, 9], 12))
    path = plot_success_against_calibration({"p": draws}, tmp_path / "c.png")
    height, width = matplotlib.image.imread(path).shape[:2]
    assert (width, height) == (720, 480)  # 6 x 4 inches at 120 dpi
