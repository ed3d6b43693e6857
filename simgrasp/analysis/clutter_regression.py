"""The regression gate on clutter scenes: a candidate's scenes paired with a baseline's.

Within a clutter scene the attempts depend on each other (what is left to grasp depends on
what was grasped), so the unit of the gate is the scene, as in
:mod:`simgrasp.analysis.clutter_compare`. The simulator is deterministic per scene, so the
candidate faces the baseline's scenes (the same objects, poses and calibration draw; checked
on the objects at rest before the first attempt) and each scene is a pair: a ``loss`` where
the candidate cleared fewer objects than the baseline, a ``gain`` where it cleared more.
The gate fails when the one-sided exact sign test on those scenes says the candidate is
worse at level ``alpha`` (:func:`~simgrasp.analysis.stats.sign_test_one_sided`), and states
the mean change in percent cleared per scene with its paired-bootstrap interval over scenes
and how many of the scenes that changed a candidate must lose for the gate to fail.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from simgrasp.analysis.clutter_compare import SceneOutcome, paired_bootstrap_interval
from simgrasp.analysis.stats import rejecting_losses, sign_test_one_sided
from simgrasp.errors import UserError


@dataclass(frozen=True)
class SceneVerdict:
    """A candidate's clutter scenes paired with the baseline's.

    Attributes:
        passed: False when the sign test says the candidate clears less at ``alpha``.
        scenes: paired scenes; ``objects``: the objects at rest on their tables before the
            first attempt; ``cleared`` and ``baseline_cleared``: the objects each removed.
        losses: scenes where the candidate cleared fewer objects; ``gains``: more.
        p_value: one-sided exact p-value of ``losses`` among the scenes that changed.
        change: the mean over scenes of the candidate's minus the baseline's percent cleared
            [percentage points], and ``change_interval`` its 95 % paired-bootstrap interval.
        losses_to_fail: the fewest of the ``losses + gains`` scenes that changed which, lost,
            fail the gate at ``alpha`` (one more than there are when none would).
        lost: the id of every scene lost, for a reader to look at.
    """

    passed: bool
    scenes: int
    objects: int
    cleared: int
    baseline_cleared: int
    losses: int
    gains: int
    p_value: float
    change: float
    change_interval: tuple[float, float]
    alpha: float
    losses_to_fail: int
    lost: list[str] = field(default_factory=list)

    def line(self) -> str:
        state = "PASS" if self.passed else "FAIL"
        low, high = self.change_interval
        changed = self.losses + self.gains
        return (
            f"regression {state}: {self.cleared} / {self.objects} objects cleared against the "
            f"baseline's {self.baseline_cleared} on the same {self.scenes} clutter scenes "
            f"({self.losses} scenes lost, {self.gains} gained, one-sided sign test p = "
            f"{self.p_value:.3g}, alpha {self.alpha:g}); change {self.change:+.1f} points "
            f"cleared per scene [95 % paired bootstrap: {low:+.1f}, {high:+.1f}]; "
            + (
                f"of the {changed} scenes that changed, {self.losses_to_fail} lost fail the gate"
                if self.losses_to_fail <= changed
                else f"too few of the scenes changed ({changed}) for any loss to fail the gate"
            )
        )

    def to_dict(self) -> dict:
        record = asdict(self)
        record["change_interval"] = list(self.change_interval)
        return record


def judge_scenes(
    scenes: dict[str, SceneOutcome], baseline: dict[str, SceneOutcome], alpha: float
) -> SceneVerdict:
    """Pair a candidate's clutter ``scenes`` with the baseline's (the same scene list) and
    judge (see the module docstring).

    Raises:
        UserError: the baseline holds no scene (every scene of its list was skipped), or the
            two did not face the same scenes (other ids, or other objects at rest before the
            first attempt).
    """
    if not baseline:
        raise UserError(
            "the baseline holds no clutter scene (each of its list was skipped): nothing to "
            "gate on; rewrite it with --update and more --trials"
        )
    if set(scenes) != set(baseline):
        missing = sorted(set(baseline) - set(scenes))[:3]
        extra = sorted(set(scenes) - set(baseline))[:3]
        raise UserError(
            f"the run's scenes are not the baseline's (missing {missing}, extra {extra}); "
            "run regress with the baseline's scene list"
        )
    ids = sorted(baseline)
    for scene in ids:
        if scenes[scene].on_table != baseline[scene].on_table:
            raise UserError(
                f"scene {scene} is not the baseline's (objects at rest "
                f"{list(scenes[scene].on_table)} against {list(baseline[scene].on_table)}): "
                "the world or the scene list changed; rewrite the baseline with --update"
            )
    lost = [s for s in ids if scenes[s].successes < baseline[s].successes]
    gains = sum(scenes[s].successes > baseline[s].successes for s in ids)
    differences = [scenes[s].percent_cleared - baseline[s].percent_cleared for s in ids]
    p_value = sign_test_one_sided(len(lost), gains)
    threshold = rejecting_losses(np.array([len(lost) + gains]), alpha)[0]
    low, high = paired_bootstrap_interval(differences)
    return SceneVerdict(
        passed=p_value > alpha,
        scenes=len(ids),
        objects=sum(len(baseline[s].on_table) for s in ids),
        cleared=sum(scenes[s].successes for s in ids),
        baseline_cleared=sum(baseline[s].successes for s in ids),
        losses=len(lost),
        gains=gains,
        p_value=p_value,
        change=float(np.mean(differences)),
        change_interval=(low, high),
        alpha=alpha,
        losses_to_fail=int(threshold),
        lost=lost,
    )
