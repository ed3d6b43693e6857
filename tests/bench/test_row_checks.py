"""Every kept row is checked by one schema: ``--resume`` and ``report`` accept and refuse the
same files, each refusal one line naming the line and the field, and a resumed run's summary
counts each trial of ``run.json`` exactly once, whatever was done to its rows."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from simgrasp.analysis.report import read_trials
from simgrasp.analysis.run_rows import TRIALS_FILE
from simgrasp.bench.run_folder import RUN_FILE, FolderMode
from simgrasp.bench.runner import run_benchmark, trial_list
from simgrasp.errors import UserError
from simgrasp.grasp.rectangle import Detections
from simgrasp.policies.base import NamedPolicy
from simgrasp.sim.calibration import run_calibration
from tests.helpers import box_asset, run_cli

pytestmark = pytest.mark.sim  # the resumed trials run in MuJoCo

#: No grasp: a trial ends at once (``no_candidate``), so a resume that runs some is cheap.
EMPTY = NamedPolicy("empty", lambda view, rng: Detections.empty())
TRIALS = 3


@pytest.fixture(scope="module")
def calibration():
    return run_calibration()


@pytest.fixture(scope="module")
def original(tmp_path_factory, calibration):
    """A finished 3-trial run of the box, and its trial list."""
    folder = tmp_path_factory.mktemp("original")
    specs = trial_list([box_asset(folder)], TRIALS, 0)
    run_benchmark(specs, "empty", EMPTY, folder / "run", calibration=calibration)
    return folder / "run", specs


def _listed(run_dir: Path) -> list[tuple[str, int]]:
    trials = json.loads((run_dir / RUN_FILE).read_text())["inputs"]["trials"]
    return [(name, index) for name, index, _ in trials]


def _report(capsys, run_dir: Path) -> tuple[int, str, str]:
    code, out, err = run_cli(capsys, "report", run_dir)
    return code, out, err


def _resume(run_dir: Path, specs, calibration) -> dict:
    return run_benchmark(
        specs, "empty", EMPTY, run_dir, mode=FolderMode.RESUME, calibration=calibration
    )


def _refusal(err: str) -> str:
    lines = [line for line in err.strip().splitlines() if "simgrasp: warning:" not in line]
    assert len(lines) == 1, err  # one line (beside a torn line's warning), never a traceback
    return lines[0].removeprefix("simgrasp report: error: ")


def _judge_both(capsys, run_dir: Path, specs, calibration) -> str | None:
    """Report, then resume, the mutated folder ``run_dir``; assert they agree; the refusal
    (or None when both accepted it)."""
    listed = _listed(run_dir)
    code, _, err = _report(capsys, run_dir)
    report_refusal = _refusal(err) if code != 0 else None
    if code == 0:
        counted = [(r.object, r.trial) for r in read_trials(run_dir)]
        assert len(counted) == len(set(counted)) and set(counted) <= set(listed)
        capsys.readouterr()
    try:
        summary = _resume(run_dir, specs, calibration)
    except UserError as error:
        assert code == 2, f"report accepted what --resume refused: {error}"
        assert str(error) == report_refusal  # the same words, line and field
        return report_refusal
    assert code in (0, 2) and (code == 0 or "holds no trials" in report_refusal), report_refusal
    # Accepted: the summary counts each trial of run.json exactly once.
    assert summary["overall"]["trials"] == TRIALS
    rows = read_trials(run_dir)
    assert sorted((r.object, r.trial) for r in rows) == sorted(listed)
    assert (run_dir / TRIALS_FILE).read_bytes().endswith(b"\n")
    return None


def _copy(original_dir: Path, tmp_path: Path, name: str) -> Path:
    target = tmp_path / name
    shutil.copytree(original_dir, target)
    (target / ".lock").unlink(missing_ok=True)
    return target


def _rows(run_dir: Path) -> list[dict]:
    return [json.loads(line) for line in (run_dir / TRIALS_FILE).read_text().splitlines()]


def _write(run_dir: Path, rows: list, end: str = "\n") -> None:
    lines = [row if isinstance(row, str) else json.dumps(row) for row in rows]
    (run_dir / TRIALS_FILE).write_text("\n".join(lines) + end)


def _set(rows: list[dict], index: int, **values) -> list[dict]:
    return [row | values if i == index else row for i, row in enumerate(rows)]


def _drop(rows: list[dict], index: int, field: str) -> list[dict]:
    return [{k: v for k, v in r.items() if k != field or i != index} for i, r in enumerate(rows)]


@pytest.mark.parametrize(
    ("case", "refusal"),
    [
        ("duplicate", r":4: field trial: the same trial more than once \(test_box #0\)"),
        ("trial_as_string", r":2: field trial: expected an integer, got a string '1'"),
        ("foreign_object", r":2: field object: other_box #1 is not in the trial list"),
        ("foreign_trial", r":3: field object: test_box #7 is not in the trial list"),
        ("other_seed", r":1: field seed: 5 for test_box #0, but run.json lists seed"),
        ("success_yes", r":2: field success: expected a boolean, got a string 'yes'"),
        ("success_missing", r":3: field success: missing \(every row has it\)"),
        ("other_policy", r":1: field policy: 'oracle', but run.json's policy is 'empty'"),
        ("not_an_object", r":2: not a trial row \(not a JSON object\)"),
        ("unterminated", None),
        ("torn", None),
        ("blank_lines_and_another_order", None),
    ],
)
def test_each_row_defect_is_refused_or_repaired_alike_by_resume_and_report(
    capsys, tmp_path, original, calibration, case, refusal
):
    original_dir, specs = original
    run_dir = _copy(original_dir, tmp_path, case)
    rows = _rows(run_dir)
    mutated: dict[str, tuple[list, str]] = {
        "duplicate": (rows + [rows[0]], "\n"),
        "trial_as_string": (_set(rows, 1, trial="1"), "\n"),
        "foreign_object": (_set(rows, 1, object="other_box"), "\n"),
        "foreign_trial": (_set(rows, 2, trial=7), "\n"),
        "other_seed": (_set(rows, 0, seed=5), "\n"),
        "success_yes": (_set(rows, 1, success="yes"), "\n"),
        "success_missing": (_drop(rows, 2, "success"), "\n"),
        "other_policy": (_set(rows, 0, policy="oracle"), "\n"),
        "not_an_object": ([rows[0], "[1, 2]", rows[2]], "\n"),
        # A whole last row without its newline: kept, and completed before the next append.
        "unterminated": (rows[:2], ""),
        # The writer stopped mid-row: not a row; --resume cuts it off and runs it again.
        "torn": ([rows[0], json.dumps(rows[1])[:50]], ""),
        "blank_lines_and_another_order": ([rows[2], "", rows[0]], "\n\n"),
    }
    lines, end = mutated[case]
    _write(run_dir, lines, end)
    outcome = _judge_both(capsys, run_dir, specs, calibration)
    if refusal is None:
        assert outcome is None
    else:
        assert outcome is not None and re.search(re.escape(TRIALS_FILE) + refusal, outcome)
        assert outcome.endswith("or re-run with --overwrite")


#: Values a fuzzed field is set to: every JSON type, and ones that look right but are not.
_VALUES = ["x", "2", 1, -1, 2.5, True, False, None, [], {}, [1.0], {"a": 1}, 10**30]


def test_fuzzed_rows_are_judged_alike_and_a_resume_counts_each_trial_once(
    capsys, tmp_path, original, calibration
):
    original_dir, specs = original
    rng = np.random.default_rng(29)
    outcomes = []
    for case in range(24):
        run_dir = _copy(original_dir, tmp_path, f"fuzz-{case}")
        rows = _rows(run_dir)
        lines: list = list(rows)
        end = "\n"
        for _ in range(int(rng.integers(1, 3))):
            kind = int(rng.integers(0, 6))
            index = int(rng.integers(0, len(lines)))
            if not isinstance(lines[index], dict):
                continue
            if kind == 0:  # a field set to any JSON value
                field = str(rng.choice(sorted(lines[index])))
                lines[index] = lines[index] | {field: _VALUES[int(rng.integers(len(_VALUES)))]}
            elif kind == 1:  # a field removed
                field = str(rng.choice(sorted(lines[index])))
                lines[index] = {k: v for k, v in lines[index].items() if k != field}
            elif kind == 2:  # a row repeated
                lines.append(lines[index])
            elif kind == 3:  # a row lost
                del lines[index]
            elif kind == 4:  # the file cut anywhere (a torn or a lost last row)
                text = "\n".join(json.dumps(r) if isinstance(r, dict) else r for r in lines)
                cut = int(rng.integers(1, len(text) + 1))
                lines, end = text[:cut].split("\n"), ""
                break
            else:  # the last newline lost
                end = ""
        if not lines or lines == [""]:
            lines = []
        _write(run_dir, lines, end)
        outcomes.append(_judge_both(capsys, run_dir, specs, calibration))
    refused = [o for o in outcomes if o is not None]
    assert 0 < len(refused) < len(outcomes)  # the fuzz reached both verdicts
