"""Argument types shared by the commands: each rejects a bad value with a one-line message."""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from simgrasp.errors import UserError


def positive_int(text: str) -> int:
    """A whole number >= 1 (trial counts, threads, workers)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def _checked(parse: type, check: str) -> Callable[[str], Any]:
    """An argparse type: ``parse(text)`` checked by ``simgrasp.bench.run_limits.<check>``
    (imported when an argument is parsed: ``--help`` loads no simulator), its UserError
    turned into argparse's usage error with the same text."""

    def convert(text: str) -> Any:
        from simgrasp.bench import run_limits

        try:
            value = parse(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        try:
            return getattr(run_limits, check)(value, "it")
        except UserError as error:  # "it must be ...": argparse names the option first
            raise argparse.ArgumentTypeError(str(error).removeprefix("it ")) from None

    return convert


#: ``--trials``: 1 .. ``simgrasp.bench.run_limits.MAX_TRIALS``.
trial_count = _checked(int, "check_trials")
#: ``--seed``: 0 .. ``simgrasp.bench.run_limits.MAX_SEED``.
run_seed = _checked(int, "check_seed")
#: ``--workers``: 1 .. ``simgrasp.bench.run_limits.MAX_WORKERS``.
worker_count = _checked(int, "check_workers")
#: ``--policy-timeout``: seconds above 0.
seconds = _checked(float, "check_seconds")


def positive_float(text: str) -> float:
    """A finite number > 0 (time limits, seconds)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not value > 0.0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a finite number above 0, got {text}")
    return value


def seed_list(text: str) -> list[int]:
    """A comma list of distinct whole numbers (run seeds), e.g. ``0,1,2``."""
    try:
        seeds = [int(part) for part in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a comma list of whole numbers, got {text!r}"
        ) from None
    if len(set(seeds)) != len(seeds):
        raise argparse.ArgumentTypeError(f"seeds must differ, got {text}")
    return [run_seed(str(seed)) for seed in seeds]


def listed_image_ids(spec: str, option: str = "--images") -> list[int]:
    """The image ids that ``spec`` lists: a JSON file holding a list, or ``FILE:KEY`` for a
    list inside it (dots descend); ``option`` names the option in the messages."""
    path, _, key = spec.partition(":")
    try:
        chosen = json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError) as error:
        raise UserError(f"{option}: cannot read {path}: {error}") from None
    for part in key.split(".") if key else ():
        if not isinstance(chosen, dict) or part not in chosen:
            raise UserError(f"{option}: {path} has no key {key!r}")
        chosen = chosen[part]
    try:
        if not isinstance(chosen, list):
            raise TypeError
        return [int(i) for i in chosen]
    except (TypeError, ValueError):
        raise UserError(f"{option}: {spec} is not a list of image ids") from None


def _fraction_in(text: str, zero_allowed: bool) -> float:
    interval = "[0, 1)" if zero_allowed else "(0, 1)"
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number in {interval}, got {text!r}") from None
    if not (0.0 <= value < 1.0 and (zero_allowed or value > 0.0)):
        raise argparse.ArgumentTypeError(f"must be in {interval}, got {value}")
    return value


def fraction(text: str) -> float:
    """A number in (0, 1): a rate, a significance level."""
    return _fraction_in(text, zero_allowed=False)


def fraction_or_zero(text: str) -> float:
    """A number in [0, 1): a share that may be none."""
    return _fraction_in(text, zero_allowed=True)
