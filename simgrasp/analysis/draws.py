"""A run over several calibration draws: its folders, and rates that respect the draws.

The ``paper`` protocol estimates the camera calibration once per draw from noisy marker
images, and every trial of a draw shares that estimate, so trials of one draw are not
independent: seed 0's draw misplaces the workspace by 0.49 mm, seed 11's by 3.06 mm, and the
shipped detector's success differs by 12 points between them. A run of ``K`` draws keeps
each draw's trials in a run folder of its own, ``RUN/draw-<k>/`` (trial ``t`` of every
object in draw ``t mod K``), and reports:

- the pooled rate (every trial), with an interval over the draws (Student's t on the
  per-draw rates, :func:`~simgrasp.analysis.stats.draw_mean_interval`);
- each draw's calibration error and rate, and the draws' mean ± sd.

A run of one draw is its own folder (no ``draw-*`` inside), as every run before draws were.
"""

from __future__ import annotations

import json
import statistics
from collections.abc import Sequence
from pathlib import Path

from simgrasp.analysis.record import TrialRecord
from simgrasp.analysis.report import (
    SUMMARY_FILE,
    TABLE_FILE,
    format_report,
    read_trials,
    summarize,
)
from simgrasp.analysis.stats import draw_mean_interval, wilson_interval
from simgrasp.output_paths import write_text_atomically

#: The folder of draw ``k`` inside a run of several draws.
DRAW_FOLDER = "draw-{}"
#: The file a run of several draws writes beside its draw folders.
DRAWS_FILE = "draws.json"


def draw_folder(run_dir: Path, draw: int) -> Path:
    return Path(run_dir) / DRAW_FOLDER.format(draw)


def draw_folders(run_dir: Path) -> list[Path]:
    """The draw folders of a run of several draws, in draw order; ``[]`` for one draw."""
    found: list[Path] = []
    while draw_folder(run_dir, len(found)).is_dir():
        found.append(draw_folder(run_dir, len(found)))
    return found


def read_run(run_dir: Path) -> list[TrialRecord]:
    """Every trial row of a run: its draw folders' rows in draw order, or its own."""
    folders = draw_folders(run_dir) or [Path(run_dir)]
    return [row for folder in folders for row in read_trials(folder)]


def _rate(rows: Sequence[TrialRecord]) -> float | None:
    return sum(r.success for r in rows) / len(rows) if rows else None


def _split_rates(rows: Sequence[TrialRecord], draws: list[int]) -> dict:
    """Pooled rate, per-draw rates, their mean ± sd and the interval over draws."""
    per_draw = [[r for r in rows if (r.calibration_draw or 0) == d] for d in draws]
    rates = [_rate(group) for group in per_draw]
    successes = sum(r.success for r in rows)
    known = [r for r in rates if r is not None]
    result: dict = {
        "successes": successes,
        "trials": len(rows),
        "success_rate": round(successes / len(rows), 6) if rows else None,
        "draw_rates": [None if r is None else round(r, 6) for r in rates],
        "draw_mean": round(statistics.fmean(known), 6) if known else None,
        "draw_sd": round(statistics.stdev(known), 6) if len(known) > 1 else None,
    }
    if len(known) > 1:
        low, high = draw_mean_interval(known)
        result["interval95"], result["interval"] = [round(low, 6), round(high, 6)], "draws_t"
    else:  # one draw: the interval cannot see the calibration's share of the variation
        low, high = wilson_interval(successes, len(rows))
        result["interval95"], result["interval"] = [round(low, 6), round(high, 6)], "wilson"
    return result


def summarize_draws(rows: Sequence[TrialRecord]) -> dict:
    """The rates of a run's rows over its calibration draws (module docstring): overall and
    per split (familiar, unseen, custom), and each draw's calibration error [mm]."""
    draws = sorted({r.calibration_draw or 0 for r in rows})
    errors = {
        d: next(r.calibration_error_mm for r in rows if (r.calibration_draw or 0) == d)
        for d in draws
    }
    splits = sorted({r.split for r in rows})
    return {
        "draws": len(draws),
        "calibration_error_mm": [errors[d] for d in draws],
        "overall": _split_rates(rows, draws),
        "splits": {s: _split_rates([r for r in rows if r.split == s], draws) for s in splits},
    }


def format_draws(summary: dict) -> str:
    """Markdown: per split the pooled rate with its interval over draws, mean ± sd, and each
    draw's rate beside its calibration error."""
    if summary["draws"] < 2:
        return (
            "One calibration draw: the interval treats the trials as independent, though "
            "they share one calibration (run with --calibrations K to see its spread).\n"
        )
    errors = " ".join(f"{e:.2f}" for e in summary["calibration_error_mm"])
    lines = [
        f"Over {summary['draws']} calibration draws (errors {errors} mm); the interval is "
        "Student's t over the draws' rates:",
        "",
        "| | Suc./Tr. | pooled | 95 % over draws | draws mean ± sd | per draw |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for name, rates in [("all", summary["overall"]), *summary["splits"].items()]:
        low, high = rates["interval95"]
        per_draw = " ".join("–" if r is None else f"{100 * r:.0f}" for r in rates["draw_rates"])
        sd = rates["draw_sd"] or 0.0
        lines.append(
            f"| {name} | {rates['successes']} / {rates['trials']} | "
            f"{100 * rates['success_rate']:.1f} % | {100 * low:.1f}–{100 * high:.1f} % | "
            f"{100 * rates['draw_mean']:.1f} ± {100 * sd:.1f} % | {per_draw} |"
        )
    return "\n".join(lines) + "\n"


def write_pooled_report(run_dir: Path) -> dict:
    """Write a run of several draws' pooled ``summary.json`` (with ``calibration_draws``),
    ``table.md`` and ``draws.json`` beside its draw folders; return the summary."""
    rows = read_run(run_dir)
    summary = summarize(rows)
    summary["calibration_draws"] = summarize_draws(rows)
    run_dir = Path(run_dir)
    write_text_atomically(run_dir / SUMMARY_FILE, json.dumps(summary, indent=2) + "\n")
    write_text_atomically(
        run_dir / DRAWS_FILE, json.dumps(summary["calibration_draws"], indent=2) + "\n"
    )
    table = format_report(summary) + "\n" + format_draws(summary["calibration_draws"])
    write_text_atomically(run_dir / TABLE_FILE, table)
    return summary
