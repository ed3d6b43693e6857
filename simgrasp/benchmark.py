"""Many trials: the run's trial list, progress, and ``results/<run-id>/`` on disk.

Each finished trial is appended to ``trials.jsonl`` at once (and flushed), so a run that stops
midway keeps every trial it finished; ``resume=True`` skips the trials already in the file.
``summary.json`` and ``table.md`` are derived from the rows by :mod:`simgrasp.report`.
"""

from __future__ import annotations

import json
import sys
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

from simgrasp.outcome import Failure
from simgrasp.policies.base import Policy
from simgrasp.report import TRIALS_FILE, read_trials, write_report
from simgrasp.sim.calibration import Calibration, run_calibration
from simgrasp.sim.objects.asset import ObjectAsset
from simgrasp.trial import ObjectSession, TrialConfig, base_row, run_trial, trial_seed

RESULTS_DIR = Path(__file__).resolve().parents[1] / "results"


@dataclass(frozen=True)
class TrialSpec:
    """One entry of a run's trial list."""

    asset: ObjectAsset
    trial: int
    seed: int


def trial_list(objects: Sequence[ObjectAsset], trials: int, run_seed: int) -> list[TrialSpec]:
    """Every object's trials ``0 .. trials-1``, each with its own derived seed."""
    return [
        TrialSpec(asset, i, trial_seed(run_seed, asset.name, i))
        for asset in objects
        for i in range(trials)
    ]


ProgressFn = Callable[[int, int, dict], None]


def print_progress(stream: TextIO | None = None) -> ProgressFn:
    """A progress callback printing one line per finished trial and the running rate
    (to ``stream``, default: the standard error of the moment)."""
    started = time.perf_counter()
    successes = 0

    def report(done: int, total: int, row: dict) -> None:
        nonlocal successes
        successes += bool(row["success"])
        outcome = "success" if row["success"] else row["failure"]
        elapsed = time.perf_counter() - started
        print(
            f"[{done:>4}/{total}] {row['object']:<18} #{row['trial']:<3} {outcome:<13} "
            f"running success {100 * successes / done:5.1f}%  ({elapsed:6.1f} s)",
            file=stream or sys.stderr,
            flush=True,
        )

    return report


def run_benchmark(
    specs: Sequence[TrialSpec],
    policy_name: str,
    policy: Policy,
    run_dir: Path,
    config: TrialConfig = TrialConfig(),
    progress: ProgressFn | None = None,
    resume: bool = False,
    calibration: Calibration | None = None,
    save_media: bool = False,
) -> dict:
    """Run ``specs`` with ``policy`` into ``run_dir``; return the summary.

    Trials are run object by object so each object's world is built once. An exception that
    escapes a trial is recorded as a ``physics_error`` row with its message (and the full
    traceback in ``errors.log``), and the run goes on. ``save_media`` writes each trial's
    view with its grasps and a side-camera video into ``run_dir/media/``.
    """
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    trials_path = run_dir / TRIALS_FILE
    done_keys: set[tuple[str, int]] = set()
    if resume and trials_path.exists():
        done_keys = {(r["object"], r["trial"]) for r in read_trials(run_dir)}
    elif trials_path.exists():
        trials_path.unlink()
    pending = [s for s in specs if (s.asset.name, s.trial) not in done_keys]
    calibration = calibration or run_calibration(config.world)

    total, done = len(specs), len(specs) - len(pending)
    session: ObjectSession | None = None
    with trials_path.open("a") as trials_file:
        for spec in pending:
            if session is None or session.asset != spec.asset:
                if session is not None:
                    session.close()
                session = ObjectSession(
                    spec.asset, config, run_dir / "media" if save_media else None
                )
            try:
                row = run_trial(
                    session, spec.trial, spec.seed, policy_name, policy, calibration, config
                )
            except Exception as error:  # noqa: BLE001 - recorded, the run goes on
                row = _error_row(spec, policy_name, config, calibration, error)
                with (run_dir / "errors.log").open("a") as log:
                    log.write(f"{spec.asset.name} #{spec.trial}:\n{traceback.format_exc()}\n")
            trials_file.write(json.dumps(row) + "\n")
            trials_file.flush()
            done += 1
            if progress is not None:
                progress(done, total, row)
    if session is not None:
        session.close()
    return write_report(run_dir, read_trials(run_dir))


def _error_row(
    spec: TrialSpec,
    policy_name: str,
    config: TrialConfig,
    calibration: Calibration,
    error: Exception,
) -> dict:
    row = base_row(spec.asset, spec.trial, spec.seed, policy_name, config, calibration)
    row["failure"] = Failure.PHYSICS_ERROR.value
    row["error"] = f"{type(error).__name__}: {error}"
    return row
