"""The values a run accepts, checked once for the command line and the Python API.

Each check returns the value or raises a one-line :class:`~simgrasp.errors.UserError`
``NAME must be ..., got VALUE``; the command line's argument types
(:mod:`simgrasp.cli.arguments`) give argparse the same text after ``argument --NAME:``, and
:class:`~simgrasp.bench.benchmark.Benchmark` names its own arguments (``trials``) with it.

The bounds keep a typo from becoming a run that never ends (``--trials 99999999999999999999``
once stalled while building its trial list).
"""

from __future__ import annotations

import math

from simgrasp.errors import UserError

#: Most trials per object (scenes per run, under a clutter protocol).
MAX_TRIALS = 10_000
#: Most trials (or scenes) in one run: objects x trials.
MAX_RUN_TRIALS = 200_000
#: Run seeds are 0 .. MAX_SEED (numpy's SeedSequence takes no negative entropy).
MAX_SEED = 2**32 - 1
#: Most worker processes of one machine.
MAX_WORKERS = 512


def whole_number(value: object, name: str, low: int, high: int) -> int:
    """``value`` when it is a whole number (not a bool, not a string) in ``[low, high]``."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise UserError(f"{name} must be a whole number from {low} to {high}, got {value!r}")
    if not low <= value <= high:
        raise UserError(f"{name} must be a whole number from {low} to {high}, got {value}")
    return value


def check_trials(value: object, name: str = "--trials") -> int:
    """Trials per object (scenes, under a clutter protocol): 1 .. :data:`MAX_TRIALS`."""
    return whole_number(value, name, 1, MAX_TRIALS)


def check_run_size(objects: int, trials: int) -> None:
    """Refuse a run of more than :data:`MAX_RUN_TRIALS` trials."""
    if objects * trials > MAX_RUN_TRIALS:
        raise UserError(
            f"{objects} objects x {trials} trials is {objects * trials} trials, more than one "
            f"run holds ({MAX_RUN_TRIALS}); run fewer objects or trials per run"
        )


def check_seed(value: object, name: str = "--seed") -> int:
    """A run seed: 0 .. :data:`MAX_SEED`."""
    return whole_number(value, name, 0, MAX_SEED)


def check_workers(value: object, name: str = "--workers") -> int:
    """Worker processes: 1 .. :data:`MAX_WORKERS`."""
    return whole_number(value, name, 1, MAX_WORKERS)


def check_seconds(value: object, name: str) -> float:
    """A time limit [s]: a finite number above 0."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise UserError(f"{name} must be a number of seconds above 0, got {value!r}")
    if not (value > 0 and math.isfinite(value)):
        raise UserError(f"{name} must be a number of seconds above 0, got {value}")
    return float(value)
