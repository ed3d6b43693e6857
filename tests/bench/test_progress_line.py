"""Progress as a person reads it: one live line on a terminal, a line per trial elsewhere."""

from __future__ import annotations

import io

from simgrasp.analysis.record import TrialRecord
from simgrasp.bench.runner import PROGRESS_BAR, Progress, print_progress
from simgrasp.grasp.outcome import Failure


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def _progress(done: int, total: int, success: bool, successes: int) -> Progress:
    row = TrialRecord(
        object="banana", category="fruits", split="familiar", trial=done - 1, seed=done,
        policy="p", depth_sensor="ideal", calibration_residual_mm=0.1, success=success,
        failure=None if success else Failure.EMPTY_GRASP,
    )  # fmt: skip
    return Progress(done, total, successes, row, elapsed_s=6.0 * done, done_here=done)


def test_a_terminal_gets_one_line_rewritten_in_place_ending_with_the_run() -> None:
    terminal = _Terminal()
    report = print_progress(terminal)
    for done in (1, 2, 3, 4):
        report(_progress(done, 4, success=done != 2, successes=done - (done >= 2)))
    text = terminal.getvalue()
    assert text.count("\n") == 1 and text.endswith("\n")  # the line ends with the last trial
    updates = text.rstrip("\n").split("\r")[1:]
    assert len(updates) == 4
    assert updates[1].startswith(
        "[" + "#" * (PROGRESS_BAR // 2) + "." * (PROGRESS_BAR // 2) + "] 2/4"
    )
    assert "running success  50.0%" in updates[1] and "empty_grasp" in updates[1]
    assert "10.0/min" in updates[3] and "ETA   0.0 min" in updates[3]


def test_a_log_or_verbose_gets_a_line_per_trial() -> None:
    for stream, live in ((io.StringIO(), None), (_Terminal(), False)):
        report = print_progress(stream, live=live)
        for done in (1, 2, 3):
            report(_progress(done, 3, success=True, successes=done))
        lines = stream.getvalue().splitlines()
        assert len(lines) == 3 and "\r" not in stream.getvalue()
        assert lines[0].startswith("[   1/3] banana") and "ETA   0.2 min" in lines[0]
        assert "10.0/min" in lines[2] and "running success 100.0%" in lines[2]
