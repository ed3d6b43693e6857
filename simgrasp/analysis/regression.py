"""The regression gate: a candidate's trials paired with a baseline's, and a one-sided test.

A baseline file stores the trial list's definition (:class:`RegressionSpec`), every trial's
outcome, the policy's label and spec, and its checkpoint's sha256. The simulator is
deterministic per trial, so the candidate runs the *same* trials and each trial is a pair:
``losses`` (the baseline succeeded, the candidate failed) against ``gains`` (the reverse).
The gate fails when the one-sided exact sign test on those discordant pairs says the
candidate is worse at level :data:`ALPHA`
(:func:`~simgrasp.analysis.stats.sign_test_one_sided`); it states the observed change with
its Agresti–Min interval and the smallest drop the trial list detects at 80 % power, given
how often two policies of equal quality disagree (``flip_rate`` each way).

A clutter baseline stores every scene's outcome instead (the objects at rest before its
first attempt and the objects cleared), judged scene by scene by
:mod:`simgrasp.analysis.clutter_regression`.

The first baselines (format 1) stored only a success count; they are refused with the
command that rewrites them.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from xml.etree import ElementTree

from simgrasp.analysis.clutter_compare import SceneOutcome
from simgrasp.analysis.clutter_regression import SceneVerdict
from simgrasp.analysis.record import TrialRecord
from simgrasp.analysis.stats import (
    first_true,
    minimum_detectable_drop,
    paired_difference_interval,
    sign_test_one_sided,
    sign_test_power,
)
from simgrasp.errors import UserError
from simgrasp.output_paths import write_text_atomically
from simgrasp.resources import shipped_dir

#: The baselines simgrasp ships (``results/baselines/<label>.json``).
BASELINES_DIR = shipped_dir("results/baselines")
BASELINE_FORMAT = "simgrasp-regression-baseline"
BASELINE_VERSION = 2
#: One-sided significance level of the gate (the false-alarm rate for an unchanged policy).
ALPHA = 0.05
#: Power at which the detectable drop is stated.
POWER = 0.8
#: How often two policies of equal quality disagree on a trial, in each direction, for the
#: detectable drop and the trial plan (not the verdict): checkpoints of the shipped
#: detector's weights moved along one direction gain 4.5-5.2 % of the trials a baseline
#: loses (results/ladder/ladder.md, 10 seeds each), separately trained checkpoints of equal
#: success disagree on 5-7 % each way (pairs in git history after 673a4d1), the same weights
#: re-saved with noise of 0.002 on 0.6-0.8 %, a code change on the same checkpoint on 0.4 %.
FLIP_RATE = 0.05


@dataclass(frozen=True)
class RegressionSpec:
    """The trial list of a regression run: objects x trials per object, run seed, protocol
    and calibration draws (see :func:`simgrasp.bench.runner.trial_list`); under the
    ``clutter`` protocol ``trials`` scenes drawn from ``objects`` in ``arrangement``
    (:func:`simgrasp.bench.clutter.scene_list`), None for the other protocols."""

    objects: str = "all"
    trials: int = 2
    seed: int = 0
    protocol: str = "paper"
    calibrations: int = 1
    arrangement: str | None = None


@dataclass(frozen=True)
class Baseline:
    """A baseline file's content.

    Attributes:
        spec: the trial list.
        outcomes: ``(object, trial) -> success`` of every trial (empty for clutter).
        policy: the label the baseline was run under; ``policy_spec``: how it was named.
        checkpoint_sha256: the checkpoint's sha256 (None for a policy without a file).
        scenes: under the clutter protocol, every scene's outcome by scene id.
    """

    spec: RegressionSpec
    outcomes: dict[tuple[str, int], bool]
    policy: str
    policy_spec: str | None = None
    checkpoint_sha256: str | None = None
    scenes: dict[str, SceneOutcome] = field(default_factory=dict)

    def summary(self) -> str:
        """One line: the successes on the trials, or the objects cleared on the scenes."""
        if self.scenes:
            cleared = sum(s.successes for s in self.scenes.values())
            objects = sum(len(s.on_table) for s in self.scenes.values())
            return f"{cleared} / {objects} objects cleared on {len(self.scenes)} scenes"
        return f"{sum(self.outcomes.values())} / {len(self.outcomes)} successes"


@dataclass(frozen=True)
class Verdict:
    """A candidate's trials paired with the baseline's.

    Attributes:
        passed: False when the sign test says the candidate is worse at ``alpha``.
        trials: paired trials; ``successes`` and ``baseline_successes`` their counts.
        losses: trials only the baseline succeeded on; ``gains``: only the candidate.
        p_value: one-sided exact p-value of ``losses`` among the discordant pairs.
        change: candidate minus baseline success rate (a fraction) and ``change_interval``
            its 95 % Agresti–Min interval.
        detectable_drop: the smallest drop this trial list detects with 80 % power at
            ``alpha`` if equal policies disagree on ``flip_rate`` of trials each way.
        lost: the ``[object, trial]`` of every loss, for a reader to look at.
    """

    passed: bool
    trials: int
    successes: int
    baseline_successes: int
    losses: int
    gains: int
    p_value: float
    change: float
    change_interval: tuple[float, float]
    alpha: float
    flip_rate: float
    detectable_drop: float | None
    lost: list[tuple[str, int]] = field(default_factory=list)

    def line(self) -> str:
        state = "PASS" if self.passed else "FAIL"
        low, high = self.change_interval
        drop = (
            f"{100 * self.detectable_drop:.1f} points"
            if self.detectable_drop is not None
            else "no drop"
        )
        return (
            f"regression {state}: {self.successes} / {self.trials} successes against the "
            f"baseline's {self.baseline_successes} on the same trials ({self.losses} lost, "
            f"{self.gains} gained, one-sided sign test p = {self.p_value:.3g}, alpha "
            f"{self.alpha:g}); change {100 * self.change:+.1f} points [95 %: "
            f"{100 * low:+.1f}, {100 * high:+.1f}]; this trial list detects a drop of "
            f"{drop} with 80 % power (equal policies disagreeing on "
            f"{100 * self.flip_rate:g} % of trials each way)"
        )

    def to_dict(self) -> dict:
        record = asdict(self)
        record["change_interval"] = list(self.change_interval)
        record["lost"] = [list(key) for key in self.lost]
        return record


def baseline_path(policy_label: str) -> Path:
    """The shipped baseline of ``policy_label``."""
    return BASELINES_DIR / f"{policy_label}.json"


def read_baseline(path: Path) -> Baseline:
    """The baseline stored at ``path``; a :class:`UserError` for a missing, damaged or
    first-format file, naming the command that writes one."""
    write = f"write it with 'simgrasp regress --policy SPEC --baseline {path} --update'"
    if not path.is_file():
        raise UserError(f"no baseline at {path}; {write}")
    try:
        data = json.loads(path.read_text())
        if data.get("format") != BASELINE_FORMAT or data.get("version") != BASELINE_VERSION:
            raise UserError(
                f"{path} is not a version-{BASELINE_VERSION} regression baseline (it holds no "
                f"per-trial outcomes to pair with); {write}"
            )
        outcomes = {(str(o), int(t)): bool(s) for o, t, s in data.get("outcomes", [])}
        scenes = {
            str(scene): SceneOutcome(tuple(objects), tuple(on_table), int(attempts), int(cleared))
            for scene, objects, on_table, attempts, cleared in data.get("scenes", [])
        }
        return Baseline(
            RegressionSpec(**data["spec"]),
            outcomes,
            str(data["policy"]),
            data.get("policy_spec"),
            data.get("checkpoint_sha256"),
            scenes,
        )
    except (OSError, json.JSONDecodeError, KeyError, TypeError, ValueError) as error:
        raise UserError(f"cannot read the baseline {path} ({error}); {write}") from None


def write_baseline(path: Path, baseline: Baseline) -> None:
    """Write ``baseline`` to ``path`` (atomically, parent folders created)."""
    record: dict[str, object] = {
        "format": BASELINE_FORMAT,
        "version": BASELINE_VERSION,
        "spec": asdict(baseline.spec),
        "policy": baseline.policy,
        "policy_spec": baseline.policy_spec,
        "checkpoint_sha256": baseline.checkpoint_sha256,
        "summary": baseline.summary(),
    }
    if baseline.scenes:
        record["scenes"] = [
            [scene, list(s.objects), list(s.on_table), s.attempts, s.successes]
            for scene, s in sorted(baseline.scenes.items())
        ]
    else:
        record["successes"] = sum(baseline.outcomes.values())
        record["trials"] = len(baseline.outcomes)
        record["outcomes"] = [[o, t, s] for (o, t), s in sorted(baseline.outcomes.items())]
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomically(path, json.dumps(record, indent=1) + "\n")


def outcomes_of(rows: Sequence[TrialRecord]) -> dict[tuple[str, int], bool]:
    """``(object, trial) -> success`` of a run's rows."""
    return {row.key: bool(row.success) for row in rows}


def judge(
    outcomes: dict[tuple[str, int], bool],
    baseline: dict[tuple[str, int], bool],
    alpha: float = ALPHA,
    flip_rate: float = FLIP_RATE,
) -> Verdict:
    """Pair a candidate's ``outcomes`` with the baseline's (the same trial list) and judge.

    Raises:
        UserError: the two did not run the same trials.
    """
    if set(outcomes) != set(baseline):
        missing = sorted(set(baseline) - set(outcomes))[:3]
        extra = sorted(set(outcomes) - set(baseline))[:3]
        raise UserError(
            f"the run's trials are not the baseline's (missing {missing}, extra {extra}); "
            "run regress with the baseline's trial list"
        )
    lost = sorted(k for k in baseline if baseline[k] and not outcomes[k])
    gains = sum(outcomes[k] and not baseline[k] for k in baseline)
    trials = len(baseline)
    p_value = sign_test_one_sided(len(lost), gains)
    successes, baseline_successes = sum(outcomes.values()), sum(baseline.values())
    return Verdict(
        passed=p_value > alpha,
        trials=trials,
        successes=successes,
        baseline_successes=baseline_successes,
        losses=len(lost),
        gains=gains,
        p_value=p_value,
        change=(successes - baseline_successes) / trials,
        change_interval=paired_difference_interval(gains, len(lost), trials),
        alpha=alpha,
        flip_rate=flip_rate,
        detectable_drop=minimum_detectable_drop(trials, flip_rate, alpha, POWER),
        lost=lost,
    )


def plan_trials(
    drop: float, objects: int, alpha: float = ALPHA, flip_rate: float = FLIP_RATE
) -> int | None:
    """The fewest trials per object (``objects`` of them) whose paired gate detects ``drop``
    with 80 % power (doubling, then bisection: the power rises with the trial count); None
    beyond 1,024 trials per object."""

    def enough(per_object: int) -> bool:
        return sign_test_power(objects * per_object, drop, flip_rate, alpha) >= POWER

    high = 1
    while not enough(high):
        if high >= 1024:
            return None
        high *= 2
    return first_true(enough, high // 2, high)  # high // 2: not enough (or 0)


def write_junit(path: Path, verdict: Verdict | SceneVerdict, name: str) -> None:
    """A JUnit XML report of ``verdict`` (one test case ``name``) for CI systems."""
    suite = ElementTree.Element(
        "testsuite",
        name="simgrasp regress",
        tests="1",
        failures="0" if verdict.passed else "1",
    )
    case = ElementTree.SubElement(suite, "testcase", classname="simgrasp.regress", name=name)
    if not verdict.passed:
        failure = ElementTree.SubElement(case, "failure", message="the policy regressed")
        failure.text = verdict.line()
    ElementTree.SubElement(case, "system-out").text = verdict.line()
    text = ElementTree.tostring(suite, encoding="unicode")
    write_text_atomically(path, '<?xml version="1.0" encoding="utf-8"?>\n' + text + "\n")
