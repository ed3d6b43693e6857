"""The rows of a run folder, checked against one schema: what every reader keeps.

``--resume`` (:mod:`simgrasp.bench.run_folder`), ``report``, ``compare``, ``regress`` and the
Python API read a folder's ``trials.jsonl`` through :func:`read_run_rows` alone, so they
accept and refuse the same files. A row is kept only when

- its line is a JSON object, read as a :class:`~simgrasp.analysis.record.TrialRecord`
  against the record's own field types (:meth:`TrialRecord.from_json`);
- its trial is in the trial list of ``run.json`` (``inputs.trials``), with the seed listed
  there, and its policy is the run's;
- no earlier line holds the same trial.

Anything else is a one-line :class:`~simgrasp.errors.UserError` naming the file, the line
and the field. The last line is the one exception, as a writer stopped mid-row leaves it:
without its newline and not JSON it is *torn* (not a row: ``--resume`` cuts it off and runs
that trial again); without its newline but a whole row it is *unterminated* (a row:
``--resume`` writes the newline before appending).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from simgrasp.analysis.record import TrialRecord
from simgrasp.errors import UserError

TRIALS_FILE = "trials.jsonl"
#: The run folder's record of its inputs (written by :mod:`simgrasp.bench.run_folder`).
RUN_FILE = "run.json"

#: What every refusal ends with: how to get a folder every reader accepts again.
_REPAIR = (
    "delete that line to keep the others (its trial runs again with --resume), or re-run "
    "with --overwrite"
)


@dataclass(frozen=True)
class NumberedRow:
    """A JSON object of ``trials.jsonl`` and its line number (from 1)."""

    line: int
    row: dict[str, Any]


@dataclass(frozen=True)
class ParsedLines:
    """The lines of a ``trials.jsonl``.

    Attributes:
        rows: each JSON object, with its line number.
        torn_offset: the byte offset where a torn last line starts, or None.
        torn_line: that line's number, or None.
        unterminated: the last row is whole but has no newline after it.
    """

    rows: list[NumberedRow]
    torn_offset: int | None = None
    torn_line: int | None = None
    unterminated: bool = False


def parse_lines(data: bytes, path: Path) -> ParsedLines:
    """The rows in ``data`` (the bytes of ``path``, a ``trials.jsonl``); blank lines skipped.

    Raises:
        UserError: a line other than the last is not a JSON object; the message names it.
    """
    rows: list[NumberedRow] = []
    offset = 0
    lines = data.split(b"\n")
    for number, line in enumerate(lines, start=1):
        is_last = number == len(lines)  # the text after the final newline ("" if none)
        if line.strip():
            try:
                row = json.loads(line)
                if not isinstance(row, dict):
                    raise ValueError("not a JSON object")
            except ValueError as error:
                if is_last:  # no newline after it: a row cut short by a crash or a full disk
                    return ParsedLines(rows, offset, number)
                reason = error.msg if isinstance(error, json.JSONDecodeError) else str(error)
                raise UserError(
                    f"{path}:{number}: not a trial row ({reason}); the file is damaged: {_REPAIR}"
                ) from None
            rows.append(NumberedRow(number, row))
            if is_last:
                return ParsedLines(rows, unterminated=True)
        offset += len(line) + 1
    return ParsedLines(rows)


@dataclass(frozen=True)
class RunRows:
    """The checked rows of a run folder.

    Attributes:
        records: each kept row, in file order.
        torn_offset, torn_line: where a torn last line starts (bytes, line number), or None.
        unterminated: the last row has no newline after it.
    """

    records: list[TrialRecord]
    torn_offset: int | None = None
    torn_line: int | None = None
    unterminated: bool = False


@dataclass(frozen=True)
class TrialList:
    """What ``run.json`` says a folder's rows may be.

    Attributes:
        seeds: each trial's seed by its key (``(object, trial)``; a clutter scene's by
            ``scene id``).
        clutter: the list is of clutter scenes.
        policy: the policy label of the run's rows.
    """

    seeds: dict[Any, int]
    clutter: bool
    policy: str | None


def read_trial_list(run_dir: Path) -> TrialList | None:
    """The trial list ``run_dir/run.json`` records; None for a folder without ``run.json``.

    Raises:
        UserError: ``run.json`` is not readable JSON, or holds no trial list.
    """
    path = Path(run_dir) / RUN_FILE
    if not path.is_file():
        return None
    try:
        inputs = json.loads(path.read_text())["inputs"]
        entries = inputs["trials"]
        policy = inputs.get("policy", {}).get("name")
        if entries and isinstance(entries[0][2], list):  # a clutter run: [id, seed, objects]
            return TrialList({str(e[0]): int(e[1]) for e in entries}, True, policy)
        return TrialList({(str(e[0]), int(e[1])): int(e[2]) for e in entries}, False, policy)
    except (OSError, ValueError, KeyError, TypeError, IndexError, AttributeError) as error:
        raise UserError(
            f"{path}: not a run record simgrasp can read ({type(error).__name__}: {error}); "
            "re-run the folder with --overwrite"
        ) from None


def check_rows(
    rows: Sequence[NumberedRow], path: Path, trial_list: TrialList | None
) -> list[TrialRecord]:
    """Each row of ``path`` as a :class:`TrialRecord`, checked (module docstring).

    Raises:
        UserError: ``PATH:LINE: field NAME: ...`` for the first row that is not kept.
    """
    records: list[TrialRecord] = []
    first_line: dict[tuple[str, int], int] = {}
    for numbered in rows:
        where = f"{path}:{numbered.line}"
        try:
            record = TrialRecord.from_json(numbered.row)
            if trial_list is not None:
                _check_listed(record, trial_list)
        except UserError as error:
            raise UserError(f"{where}: {error}; {_REPAIR}") from None
        try:
            key = record.key
        except (KeyError, TypeError, ValueError):
            raise UserError(f"{where}: field scene: has no id and attempt; {_REPAIR}") from None
        if key in first_line:
            raise UserError(
                f"{where}: field trial: the same trial more than once ({key[0]} #{key[1]}) - "
                f"first on line {first_line[key]}: two runs wrote into one folder; {_REPAIR}"
            )
        first_line[key] = numbered.line
        records.append(record)
    return records


def _check_listed(record: TrialRecord, trial_list: TrialList) -> None:
    """A :class:`UserError` (``field NAME: ...``) when ``record`` is not a trial of the list."""
    if trial_list.policy is not None and record.policy != trial_list.policy:
        raise UserError(
            f"field policy: {record.policy!r}, but run.json's policy is {trial_list.policy!r}"
        )
    if trial_list.clutter:
        if record.scene is None or not isinstance(record.scene.get("id"), str):
            raise UserError("field scene: missing in a clutter run (it names the row's scene)")
        if not isinstance(record.scene.get("attempt"), int):
            raise UserError("field scene: its attempt is not an integer")
        key: Any = record.scene["id"]
        what = f"scene {key}"
    else:
        key = (record.object, record.trial)
        what = f"{record.object} #{record.trial}"
    if key not in trial_list.seeds:
        field = "scene" if trial_list.clutter else "object"
        raise UserError(
            f"field {field}: {what} is not in the trial list of run.json "
            f"({len(trial_list.seeds)} {'scenes' if trial_list.clutter else 'trials'})"
        )
    if record.seed != trial_list.seeds[key]:
        raise UserError(
            f"field seed: {record.seed} for {what}, but run.json lists seed {trial_list.seeds[key]}"
        )


def read_run_rows(run_dir: Path) -> RunRows:
    """The checked rows of ``run_dir/trials.jsonl`` against ``run_dir/run.json`` (no file:
    no rows).

    Raises:
        UserError: a line is damaged, or a row is not kept (module docstring).
    """
    path = Path(run_dir) / TRIALS_FILE
    if not path.is_file():
        return RunRows([])
    parsed = parse_lines(path.read_bytes(), path)
    trial_list = read_trial_list(run_dir) if parsed.rows else None
    records = check_rows(parsed.rows, path, trial_list)
    return RunRows(records, parsed.torn_offset, parsed.torn_line, parsed.unterminated)
