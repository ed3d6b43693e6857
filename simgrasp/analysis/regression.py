"""The regression benchmark: a small fixed trial list whose success rate must not drop.

A baseline (``results/baselines/<policy>.json``) stores the trial list's definition and the
success count it gave. A new run passes if its success count is at least the binomial lower
bound below the baseline: ``n p - z sqrt(n p (1 - p))`` with the baseline's rate ``p`` (at
least 1.5 trials' worth of spread, so a near-perfect baseline still tolerates one flip).
``z = 2.33`` is a one-sided 1 % test: a change that only reshuffles noise passes, a change
that breaks grasping does not.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path

from simgrasp.errors import UserError
from simgrasp.resources import shipped_dir

BASELINES_DIR = shipped_dir("results/baselines")
#: One-sided z of the tolerated drop (1 % false-alarm rate).
Z_TOLERANCE = 2.33
#: The smallest tolerated drop, in trials.
MIN_TOLERANCE_TRIALS = 1.5


@dataclass(frozen=True)
class RegressionSpec:
    """The trial list of a regression run."""

    policy: str
    objects: str = "all"
    trials: int = 2
    seed: int = 0
    protocol: str = "paper"


@dataclass(frozen=True)
class Verdict:
    """The outcome of comparing a run with its baseline."""

    passed: bool
    successes: int
    trials: int
    baseline_successes: int
    minimum_successes: int

    def line(self) -> str:
        state = "PASS" if self.passed else "FAIL"
        return (
            f"regression {state}: {self.successes} / {self.trials} successes "
            f"(baseline {self.baseline_successes}, minimum {self.minimum_successes})"
        )


def minimum_successes(baseline_successes: int, trials: int) -> int:
    """The fewest successes a run of ``trials`` may have against a baseline's count."""
    p = baseline_successes / trials
    spread = max(Z_TOLERANCE * math.sqrt(trials * p * (1 - p)), MIN_TOLERANCE_TRIALS)
    return max(0, math.ceil(baseline_successes - spread))


def baseline_path(policy_label: str) -> Path:
    return BASELINES_DIR / f"{policy_label}.json"


def read_baseline(path: Path) -> tuple[RegressionSpec, int, int]:
    """The spec, success count and trial count stored at ``path``."""
    if not path.is_file():
        raise UserError(f"no baseline at {path}; create it with 'simgrasp regress --update'")
    data = json.loads(path.read_text())
    return RegressionSpec(**data["spec"]), int(data["successes"]), int(data["trials"])


def write_baseline(path: Path, spec: RegressionSpec, successes: int, trials: int) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    record = {"spec": asdict(spec), "successes": successes, "trials": trials}
    path.write_text(json.dumps(record, indent=2) + "\n")


def judge(successes: int, trials: int, baseline_successes: int, baseline_trials: int) -> Verdict:
    """Compare a run's success count with the baseline's (same trial list)."""
    if trials != baseline_trials:
        raise UserError(f"the run has {trials} trials but the baseline {baseline_trials}")
    minimum = minimum_successes(baseline_successes, trials)
    return Verdict(successes >= minimum, successes, trials, baseline_successes, minimum)
