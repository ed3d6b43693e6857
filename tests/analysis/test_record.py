"""The trial row schema: an exact round trip for every committed row, strict on bad rows,
and the notebook reader's rates equal to the summary written by the run."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from simgrasp.analysis import TrialRecord, read_run
from simgrasp.errors import UserError
from simgrasp.grasp.outcome import Failure

RESULTS = Path(__file__).resolve().parents[2] / "results"
RUNS = ["oracle-all-10", "pca-all-10", "default-all-10"]


@pytest.mark.parametrize("run", RUNS)
def test_every_committed_row_round_trips_exactly(run):
    rows = [json.loads(line) for line in (RESULTS / run / "trials.jsonl").open()]
    assert len(rows) == 240
    for row in rows:
        record = TrialRecord.from_json(row)
        assert record.to_json() == row
        assert record.failure is None or isinstance(record.failure, Failure)


def test_bad_rows_are_refused_with_what_is_wrong():
    row = json.loads((RESULTS / RUNS[0] / "trials.jsonl").open().readline())
    with pytest.raises(UserError, match=r"unknown fields \['colour'\]"):
        TrialRecord.from_json(row | {"colour": "red"})
    with pytest.raises(UserError, match="failure 'exploded'; valid: no_candidate, no_depth"):
        TrialRecord.from_json(row | {"failure": "exploded"})
    incomplete = {k: v for k, v in row.items() if k != "seed"}
    with pytest.raises(UserError, match="incomplete.*seed"):
        TrialRecord.from_json(incomplete)


@pytest.mark.parametrize("run", RUNS)
def test_read_run_rates_equal_the_written_summary(run):
    results = read_run(RESULTS / run)
    summary = json.loads((RESULTS / run / "summary.json").read_text())
    assert results.success_rate() == pytest.approx(summary["overall"]["success_rate"])
    for split, tally in summary["splits"].items():
        assert results.success_rate(split=split) == pytest.approx(tally["success_rate"])
