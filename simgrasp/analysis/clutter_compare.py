"""Comparing policies on the identical clutter scenes: paired by scene.

Under the ``clutter`` protocol a policy's attempts depend on what it did before (a scene is
grasped until clear), so attempts cannot be paired across policies; scenes can. Every
policy faces the same scenes (same objects, drop poses, friction and calibration draw: the
scene list and the calibration derive from the run seed), which is checked on the rows:
a scene's objects and the objects that came to rest on the table before its first attempt
must be the same for every policy.

Per policy: the attempts' success rate (Wilson 95 %), the percent of objects cleared and
its mean over scenes. Per pair of policies, on each scene's percent cleared: the mean paired
difference with a 95 % paired-bootstrap interval over scenes, the Wilcoxon signed-rank test
(two-sided, zero differences dropped), and the smallest mean difference the scene count
detects with 80 % power (normal approximation of the paired test at the observed spread).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from itertools import combinations

import numpy as np
from scipy.stats import norm, wilcoxon

from simgrasp.analysis.record import TrialRecord
from simgrasp.analysis.stats import wilson_interval

#: Significance level of the verdicts and of the detectable difference.
ALPHA = 0.05
#: Power at which the detectable difference is stated.
POWER = 0.8
#: Paired-bootstrap resamples of the scenes, and their seed.
BOOTSTRAP_RESAMPLES = 10_000
BOOTSTRAP_SEED = 0


@dataclass(frozen=True)
class SceneOutcome:
    """One policy on one scene: objects that came to rest on the table, objects its
    successful grasps removed, attempts and successes."""

    objects: tuple[str, ...]
    on_table: tuple[str, ...]
    attempts: int
    successes: int

    @property
    def percent_cleared(self) -> float:
        return 100.0 * self.successes / len(self.on_table) if self.on_table else 0.0


def scene_outcomes(rows: Sequence[TrialRecord]) -> dict[str, SceneOutcome]:
    """Each scene's :class:`SceneOutcome`, by scene id, from a clutter run's attempt rows."""
    by_scene: dict[str, list[TrialRecord]] = {}
    for row in rows:
        if row.scene is None:
            raise ValueError(f"{row.object} #{row.trial} is not a clutter attempt")
        by_scene.setdefault(str(row.scene["id"]), []).append(row)
    outcomes = {}
    for scene, attempts in by_scene.items():
        first = min(attempts, key=lambda r: r.scene["attempt"])  # type: ignore[index]
        assert first.scene is not None
        outcomes[scene] = SceneOutcome(
            tuple(first.scene["objects"]),
            tuple(first.scene["on_table"]),
            len(attempts),
            sum(r.success for r in attempts),
        )
    return outcomes


def _policy_rates(rows: Sequence[TrialRecord], scenes: dict[str, SceneOutcome]) -> dict:
    successes, attempts = sum(r.success for r in rows), len(rows)
    cleared = sum(s.successes for s in scenes.values())
    objects = sum(len(s.on_table) for s in scenes.values())
    low, high = wilson_interval(successes, attempts)
    return {
        "scenes": len(scenes),
        "attempts": attempts,
        "successes": successes,
        "success_rate": successes / attempts if attempts else None,
        "wilson95": [round(low, 6), round(high, 6)],
        "objects": objects,
        "cleared": cleared,
        "percent_cleared": 100.0 * cleared / objects if objects else None,
        "mean_percent_cleared": float(np.mean([s.percent_cleared for s in scenes.values()])),
    }


def paired_bootstrap_interval(
    differences: Sequence[float], confidence: float = 0.95
) -> tuple[float, float]:
    """Percentile interval of the mean of ``differences`` over :data:`BOOTSTRAP_RESAMPLES`
    resamples of the scenes with replacement (seeded: the same rows give the same interval)."""
    values = np.asarray(differences, dtype=np.float64)
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    means = values[rng.integers(0, len(values), (BOOTSTRAP_RESAMPLES, len(values)))].mean(axis=1)
    tail = 100 * (1 - confidence) / 2
    return float(np.percentile(means, tail)), float(np.percentile(means, 100 - tail))


def detectable_mean_difference(sd: float, scenes: int) -> float | None:
    """The smallest mean paired difference that a two-sided paired test at :data:`ALPHA`
    detects with :data:`POWER` over ``scenes`` scenes whose differences spread by ``sd``
    (normal approximation); None with fewer than two scenes."""
    if scenes < 2:
        return None
    return (float(norm.ppf(1 - ALPHA / 2)) + float(norm.ppf(POWER))) * sd / math.sqrt(scenes)


def _wilcoxon_p(differences: Sequence[float]) -> float:
    if not any(d != 0 for d in differences):
        return 1.0
    return float(wilcoxon(differences, zero_method="wilcox", alternative="two-sided").pvalue)


def compare_clutter_runs(runs: Mapping[str, Sequence[TrialRecord]], scope: str) -> dict:
    """The comparison of clutter ``runs`` (label -> attempt rows) on the identical scenes.

    Raises:
        ValueError: the runs did not face the same scenes (other scene ids, objects, or
            objects at rest before the first attempt).
    """
    names = list(runs)
    scenes = {name: scene_outcomes(rows) for name, rows in runs.items()}
    first = scenes[names[0]]
    for name in names[1:]:
        if set(scenes[name]) != set(first):
            raise ValueError(f"{name} ran other scenes than {names[0]}; cannot pair them")
        for scene, outcome in scenes[name].items():
            if (outcome.objects, outcome.on_table) != (first[scene].objects, first[scene].on_table):
                raise ValueError(
                    f"scene {scene} was not the same for {name} and {names[0]} (objects "
                    f"{outcome.on_table} against {first[scene].on_table}); cannot pair them"
                )
    ids = sorted(first)
    pairs = []
    for a, b in combinations(names, 2):
        differences = [scenes[a][s].percent_cleared - scenes[b][s].percent_cleared for s in ids]
        sd = float(np.std(differences, ddof=1)) if len(ids) > 1 else 0.0
        low, high = paired_bootstrap_interval(differences)
        pairs.append(
            {
                "a": a,
                "b": b,
                "mean_difference_percent_cleared": float(np.mean(differences)),
                "bootstrap95": [round(low, 4), round(high, 4)],
                "scenes_a_cleared_more": sum(d > 0 for d in differences),
                "scenes_b_cleared_more": sum(d < 0 for d in differences),
                "wilcoxon_p": _wilcoxon_p(differences),
                "detectable_mean_difference": detectable_mean_difference(sd, len(ids)),
            }
        )
    return {
        "scope": scope,
        "scenes": len(ids),
        "policies": {n: _policy_rates(runs[n], scenes[n]) for n in names},
        "per_scene": {
            s: {
                n: {
                    "cleared": scenes[n][s].successes,
                    "on_table": len(scenes[n][s].on_table),
                    "attempts": scenes[n][s].attempts,
                }
                for n in names
            }
            for s in ids
        },  # fmt: skip
        "pairs": pairs,
    }


def reversed_pair(pair: dict) -> dict:
    """The pair ``b − a`` of a comparison's pair ``a − b`` (an entry of its ``pairs``): the
    mean difference and the interval negated and mirrored, the scene counts swapped; the
    Wilcoxon p and the detectable difference are those of either order."""
    low, high = pair["bootstrap95"]
    return {
        **pair,
        "a": pair["b"],
        "b": pair["a"],
        "mean_difference_percent_cleared": -pair["mean_difference_percent_cleared"],
        "bootstrap95": [-high, -low],
        "scenes_a_cleared_more": pair["scenes_b_cleared_more"],
        "scenes_b_cleared_more": pair["scenes_a_cleared_more"],
    }


def find_pair(comparison: dict, a: str, b: str) -> dict:
    """The pair ``a − b`` of ``comparison``, whichever order it lists the two in.

    Raises:
        KeyError: the comparison does not hold both.
    """
    for pair in comparison["pairs"]:
        if (pair["a"], pair["b"]) == (a, b):
            return pair
        if (pair["a"], pair["b"]) == (b, a):
            return reversed_pair(pair)
    raise KeyError(f"{comparison.get('scope', 'the comparison')} does not compare {a} and {b}")


def format_clutter_comparison(comparison: dict) -> str:
    """Markdown: each policy's attempts and clearance, each scene, and each pair's test."""
    names = list(comparison["policies"])
    lines = [
        f"Clutter, {comparison['scenes']} scenes ({comparison['scope']}), paired by scene:",
        "",
        "| Policy | attempts: success | objects cleared | mean % cleared per scene |",
        "| --- | --- | --- | --- |",
    ]
    for name in names:
        p = comparison["policies"][name]
        low, high = p["wilson95"]
        lines.append(
            f"| {name} | {p['successes']} / {p['attempts']} [{100 * low:.0f}–{100 * high:.0f}%] "
            f"| {p['cleared']} / {p['objects']} | {p['mean_percent_cleared']:.1f} |"
        )
    lines += ["", "| Scene | " + " | ".join(names) + " |",
              "| --- | " + " | ".join("---" for _ in names) + " |"]  # fmt: skip
    for scene, outcomes in comparison["per_scene"].items():
        cells = [
            f"{outcomes[n]['cleared']} / {outcomes[n]['on_table']} in {outcomes[n]['attempts']}"
            for n in names
        ]
        lines.append(f"| {scene} | " + " | ".join(cells) + " |")
    lines.append("")
    for pair in comparison["pairs"]:
        low, high = pair["bootstrap95"]
        detectable = pair["detectable_mean_difference"]
        can = "n/a" if detectable is None else f"{detectable:.1f} points"
        lines.append(
            f"{pair['a']} - {pair['b']}: {pair['mean_difference_percent_cleared']:+.1f} points "
            f"cleared per scene [95 % paired bootstrap {low:+.1f}, {high:+.1f}], "
            f"{pair['scenes_a_cleared_more']} scenes to {pair['scenes_b_cleared_more']}, "
            f"Wilcoxon p = {pair['wilcoxon_p']:.3g}; {comparison['scenes']} scenes detect a "
            f"mean difference of {can} (80 % power, alpha {ALPHA:g})"
        )
    return "\n".join(lines) + "\n"
