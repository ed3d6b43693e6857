"""The trial row schema: an exact round trip for every committed row, strict on bad rows,
the notebook reader's rates equal to the summary written by the run, and the summary's
table in whole percent with Wilson intervals."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from simgrasp.analysis import TrialRecord, format_overview, format_table, read_run, summarize
from simgrasp.errors import UserError
from simgrasp.grasp.outcome import Failure

RESULTS = Path(__file__).resolve().parents[2] / "results"
#: The main job's runs (results/main), one calibration draw each: 24 objects x 2 trials.
RUNS = [f"main/{policy}/draw-{draw}" for policy in ("default", "pca") for draw in range(5)]
#: One committed row of each kind (tests/analysis/test_record_rows.py): no results/ needed.
FIXTURE_ROWS = Path(__file__).resolve().parent / "fixtures" / "trial_rows.jsonl"
#: The checks of the committed runs themselves run where the checkout has them.
committed = pytest.mark.skipif(
    not all((RESULTS / run / "trials.jsonl").is_file() for run in RUNS),
    reason="a check of the committed results/, absent from this checkout "
    "(the row schema is tested on tests/analysis/fixtures/trial_rows.jsonl)",
)


@committed
@pytest.mark.parametrize("run", RUNS)
def test_every_committed_row_round_trips_exactly(run):
    rows = [json.loads(line) for line in (RESULTS / run / "trials.jsonl").open()]
    assert len(rows) == 48
    for row in rows:
        record = TrialRecord.from_json(row)
        assert record.to_json() == row
        assert record.failure is None or isinstance(record.failure, Failure)


def test_bad_rows_are_refused_with_what_is_wrong():
    row = json.loads(FIXTURE_ROWS.open().readline())
    with pytest.raises(UserError, match=r"^field colour: unknown; known fields: object, "):
        TrialRecord.from_json(row | {"colour": "red"})
    with pytest.raises(
        UserError, match="^field failure: expected one of no_candidate, no_depth, .*"
        "policy_timeout, policy_crashed, .* or null, got a string 'exploded'$"
    ):
        TrialRecord.from_json(row | {"failure": "exploded"})
    incomplete = {k: v for k, v in row.items() if k != "seed"}
    with pytest.raises(UserError, match=r"^field seed: missing \(every row has it\)$"):
        TrialRecord.from_json(incomplete)


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("trial", "2", "field trial: expected an integer, got a string '2'"),
        ("trial", True, "field trial: expected an integer, got a boolean True"),
        ("success", "yes", "field success: expected a boolean, got a string 'yes'"),
        ("success", 1, "field success: expected a boolean, got an integer 1"),
        ("score", "0.9", "field score: expected a number or null, got a string '0.9'"),
        ("timings", {"total": "fast"}, "field timings.total: expected a number, got a string"),
        ("grasp", [1, 2], "field grasp: expected an object of a number or null, got a list"),
        (
            "object_pose",
            {"position_m": [0.1, "x"]},
            "field object_pose.position_m[1]: expected a number, got a string 'x'",
        ),
    ],
)
def test_a_value_of_the_wrong_type_is_refused_naming_its_field(field, value, message):
    # The types come from TrialRecord's own annotations (an int field takes no bool, no
    # string; a float field takes a JSON integer): the one schema every reader uses.
    row = json.loads(FIXTURE_ROWS.open().readline())
    with pytest.raises(UserError, match="^" + re.escape(message)):
        TrialRecord.from_json(row | {field: value})
    assert TrialRecord.from_json(row | {"score": 1}).score == 1  # an integral JSON number


def test_a_missing_success_is_refused_not_counted_as_a_failure():
    row = json.loads(FIXTURE_ROWS.open().readline())
    with pytest.raises(UserError, match=r"^field success: missing"):
        TrialRecord.from_json({k: v for k, v in row.items() if k != "success"})


@committed
@pytest.mark.parametrize("run", RUNS)
def test_read_run_rates_equal_the_written_summary(run):
    results = read_run(RESULTS / run)
    summary = json.loads((RESULTS / run / "summary.json").read_text())
    assert results.success_rate() == pytest.approx(summary["overall"]["success_rate"])
    for split, tally in summary["splits"].items():
        assert results.success_rate(split=split) == pytest.approx(tally["success_rate"])


def _wilson_by_roots(successes: int, trials: int) -> list[float]:
    """Wilson 95 % bounds computed independently: the roots in p of
    (p_hat - p)^2 = z^2 p (1 - p) / n, i.e. (1 + z^2/n) p^2 - (2 p_hat + z^2/n) p + p_hat^2."""
    z2, p_hat = 1.959963984540054**2, successes / trials
    return sorted(np.roots([1 + z2 / trials, -(2 * p_hat + z2 / trials), p_hat**2]).real)


def _fruit_rows() -> list[TrialRecord]:
    """Familiar fruits: 3 objects x 10 trials, 27 successes; detection judged on 25 of
    them, 20 correct. Unseen tools: 1 object x 10 trials, 9 successes, none judged."""
    rows = []
    for index in range(30):
        name = ("banana", "apple", "orange")[index // 10]
        judged = index < 25
        rows.append(
            TrialRecord(
                object=name,
                category="fruits",
                split="familiar",
                trial=index % 10,
                seed=index,
                policy="p",
                depth_sensor="ideal",
                calibration_residual_mm=0.1,
                success=index >= 3,
                detection_ok=(index < 20) if judged else None,
            )
        )
    rows += [
        TrialRecord("wrench", "tools", "unseen", i, 100 + i, "p", "ideal", 0.1, success=i != 0)
        for i in range(10)
    ]
    return rows


def test_summary_holds_wilson_intervals_for_successes_and_detections():
    summary = summarize(_fruit_rows())
    fruits = summary["splits"]["familiar"]["categories"]["fruits"]
    # 27 / 30 by the roots: 0.7438 and 0.9654.
    assert fruits["wilson95"] == pytest.approx(_wilson_by_roots(27, 30), abs=1e-4)
    assert fruits["wilson95"] == pytest.approx([0.7438, 0.9654], abs=1e-4)
    assert fruits["detection_wilson95"] == pytest.approx(_wilson_by_roots(20, 25), abs=1e-4)
    assert summary["splits"]["unseen"]["detection_wilson95"] is None  # no judged trials
    banana = fruits["objects"]["banana"]  # 7 / 10
    assert banana["wilson95"] == pytest.approx(_wilson_by_roots(7, 10), abs=1e-4)
    assert summary["overall"]["wilson95"] == pytest.approx(_wilson_by_roots(36, 40), abs=1e-4)


def test_table_gives_counts_and_intervals_in_whole_percent():
    summary = summarize(_fruit_rows())
    table = format_table(summary)
    low, high = (round(100 * b) for b in _wilson_by_roots(27, 30))
    assert (low, high) == (74, 97)
    det_low, det_high = (round(100 * b) for b in _wilson_by_roots(20, 25))
    average = f"| *Average* | 27 / 30 (90%, {low}–{high}%) | 20 / 25 (80%, {det_low}–{det_high}%) |"
    assert average in table
    assert "| banana | 7 / 10 | 10 / 10 ||" in table  # object cells stay counts
    assert "| orange | 10 / 10 | 0 / 5 ||" in table
    unseen_low, unseen_high = (round(100 * b) for b in _wilson_by_roots(9, 10))
    assert table.splitlines()[-1] == (
        f"| Total | 27 / 30 (90%, {low}–{high}%) | 20 / 25 (80%, {det_low}–{det_high}%) || "
        f"Total | 9 / 10 (90%, {unseen_low}–{unseen_high}%) | n/a |"
    )
    assert not re.search(r"\d\.\d+%", table)  # no tenths of a percent anywhere
    all_low, all_high = (round(100 * b) for b in _wilson_by_roots(36, 40))
    assert f"overall: success 36 / 40 (90%, {all_low}–{all_high}%), detection 20 / 25 (80%" in (
        format_overview(summary)
    )
