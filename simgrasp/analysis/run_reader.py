"""A run folder read back for a notebook: typed records and success rates.

>>> from simgrasp.analysis import read_run
>>> run = read_run("results/main/default/draw-0")
>>> run.success_rate(split="unseen"), run.success_rates_by("category")
"""

from __future__ import annotations

import json
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from simgrasp.analysis.record import TrialRecord
from simgrasp.analysis.report import read_trials
from simgrasp.analysis.run_rows import RUN_FILE


@dataclass(frozen=True)
class RunResults:
    """The trials of one run folder.

    Attributes:
        directory: the folder.
        records: its trials, in the order they were written.
        inputs: what the run was asked (``run.json``'s ``inputs``), or None for folders
            written before simgrasp recorded them.
    """

    directory: Path
    records: tuple[TrialRecord, ...]
    inputs: dict[str, Any] | None

    def select(self, **equal: Any) -> list[TrialRecord]:
        """The records whose fields equal the given values (``split="unseen"``)."""
        return [r for r in self.records if all(getattr(r, k) == v for k, v in equal.items())]

    def success_rate(self, **equal: Any) -> float | None:
        """Successes / trials among :meth:`select` ``(**equal)``; None if there are none."""
        chosen = self.select(**equal)
        return sum(r.success for r in chosen) / len(chosen) if chosen else None

    def success_rates_by(self, field: str) -> dict[Any, float]:
        """Success rate per value of ``field`` (``"category"``, ``"object"``, ``"split"``)."""
        groups: dict[Any, list[TrialRecord]] = defaultdict(list)
        for record in self.records:
            groups[getattr(record, field)].append(record)
        return {k: sum(r.success for r in v) / len(v) for k, v in groups.items()}


def read_run(run_dir: Path | str) -> RunResults:
    """The :class:`RunResults` of a folder written by ``simgrasp run``.

    Raises:
        UserError: the folder has no readable ``trials.jsonl`` (see :func:`read_trials`).
    """
    directory = Path(run_dir)
    records = tuple(read_trials(directory))
    run_file = directory / RUN_FILE
    inputs = json.loads(run_file.read_text())["inputs"] if run_file.is_file() else None
    return RunResults(directory, records, inputs)
