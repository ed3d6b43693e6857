"""The trial row schema on a fixture of its own, so it needs no committed ``results/``.

``fixtures/trial_rows.jsonl`` holds one committed row of each kind found in the committed
runs (every failure, success with and without a detection verdict, single-object and
clutter rows, each combination of optional fields): taken verbatim, so a change of the
schema that would break the committed results breaks these tests too. The rates the
notebook reader and the summary give are checked against counts over the raw JSON.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from simgrasp.analysis import TrialRecord, read_run, summarize
from simgrasp.grasp.outcome import Failure

FIXTURE = Path(__file__).resolve().parent / "fixtures" / "trial_rows.jsonl"


def _rows() -> list[dict]:
    return [json.loads(line) for line in FIXTURE.read_text().splitlines()]


def test_the_fixture_covers_every_kind_of_row():
    rows = _rows()
    failures = {row["failure"] for row in rows}
    assert {None, "no_candidate", "empty_grasp", "collision", "slipped", "dragged"} <= failures
    assert {"landed_on_top", "unreachable", "no_depth"} <= failures
    assert any(row.get("scene") for row in rows) and any("scene" not in row for row in rows)
    assert any(row["detection_ok"] is None for row in rows)
    assert any(row.get("privileged") for row in rows)


def test_every_fixture_row_round_trips_exactly():
    for row in _rows():
        record = TrialRecord.from_json(row)
        assert record.to_json() == row
        assert record.failure is None or isinstance(record.failure, Failure)
        assert (record.failure is None) == record.success


def test_optional_fields_are_written_only_when_set():
    row = next(r for r in _rows() if "scene" not in r)
    record = TrialRecord.from_json(row)
    assert "scene" not in record.to_json() and "error" not in record.to_json()
    assert record.key == (row["object"], row["trial"])
    clutter = TrialRecord.from_json(next(r for r in _rows() if r.get("scene")))
    assert clutter.key == (clutter.scene["id"], clutter.scene["attempt"])


def _single_object_run(tmp_path: Path) -> tuple[Path, list[dict]]:
    """The fixture's single-object rows as one run folder (trial indexes made unique)."""
    rows = [r | {"trial": i} for i, r in enumerate(r for r in _rows() if "scene" not in r)]
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / "trials.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    return run_dir, rows


def test_read_run_and_the_summary_give_the_rates_counted_from_the_raw_rows(tmp_path):
    run_dir, rows = _single_object_run(tmp_path)
    results = read_run(run_dir)
    successes = sum(r["success"] for r in rows)
    assert 0 < successes < len(rows)
    assert results.success_rate() == pytest.approx(successes / len(rows))
    summary = summarize(list(results.records))
    assert summary["overall"]["trials"] == len(rows)
    assert summary["overall"]["success_rate"] == pytest.approx(successes / len(rows))
    for split in {r["split"] for r in rows}:
        chosen = [r for r in rows if r["split"] == split]
        expected = sum(r["success"] for r in chosen) / len(chosen)
        assert results.success_rate(split=split) == pytest.approx(expected)
        assert summary["splits"][split]["success_rate"] == pytest.approx(expected)
