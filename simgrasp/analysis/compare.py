"""Comparing policies that ran the identical trial list: rates, intervals, paired tests.

Every policy's rows are paired by ``(object, trial)`` (same object, pose and seed). Success
rates get Wilson 95 % intervals; each pair of policies gets an exact McNemar test on the
discordant pairs, and a one-line verdict. A last line says how small a difference the trial
count can detect (:func:`~simgrasp.analysis.stats.minimum_detectable_difference` at the pooled
success rate), so that "no significant difference" is read as "none this large".
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from itertools import combinations

from simgrasp.analysis.record import TrialRecord
from simgrasp.analysis.report import CATEGORY_ORDER
from simgrasp.analysis.stats import (
    mcnemar_exact,
    minimum_detectable_difference,
    wilson_interval,
)

#: Significance level of the verdicts.
ALPHA = 0.05
#: Power at which the detectable difference is stated.
POWER = 0.8


def _outcomes(rows: Sequence[TrialRecord]) -> dict[tuple[str, int], TrialRecord]:
    return {row.key: row for row in rows}


def _rate(rows: Sequence[TrialRecord]) -> dict:
    successes = sum(r.success for r in rows)
    low, high = wilson_interval(successes, len(rows))
    return {
        "successes": successes,
        "trials": len(rows),
        "success_rate": successes / len(rows) if rows else None,
        "wilson95": [round(low, 6), round(high, 6)],
    }


def compare_runs(runs: Mapping[str, Sequence[TrialRecord]], scope: str) -> dict:
    """The comparison of ``runs`` (policy name -> its trial rows) on the same trial list.

    ``scope`` names the trial set in verdicts (e.g. "unseen objects"). Raises ValueError if
    the runs did not run the same trials.
    """
    names = list(runs)
    keyed = {name: _outcomes(rows) for name, rows in runs.items()}
    keys = set(keyed[names[0]])
    for name in names[1:]:
        if set(keyed[name]) != keys:
            raise ValueError(f"{name} ran other trials than {names[0]}; cannot pair them")

    categories = sorted(
        {row.category for rows in runs.values() for row in rows},
        key=lambda c: (CATEGORY_ORDER.index(c) if c in CATEGORY_ORDER else 99, c),
    )
    policies = {}
    for name, rows in runs.items():
        policies[name] = {
            **_rate(rows),
            "categories": {c: _rate([r for r in rows if r.category == c]) for c in categories},
        }

    pairs = []
    for a, b in combinations(names, 2):
        only_a = sum(keyed[a][k].success and not keyed[b][k].success for k in keys)
        only_b = sum(keyed[b][k].success and not keyed[a][k].success for k in keys)
        p = mcnemar_exact(only_a, only_b)
        pairs.append(
            {
                "a": a,
                "b": b,
                "only_a_succeeded": only_a,
                "only_b_succeeded": only_b,
                "p_value": p,
                "verdict": verdict(a, b, only_a, only_b, p, scope),
            }
        )
    trials = len(keys)
    pooled = _pooled_rate(runs)
    return {
        "scope": scope,
        "trials": trials,
        "policies": policies,
        "pairs": pairs,
        "pooled_success_rate": pooled,
        "minimum_detectable_difference": _detectable(trials, pooled),
    }


def _pooled_rate(runs: Mapping[str, Sequence[TrialRecord]]) -> float | None:
    """Successes / trials over every policy's rows; None without rows."""
    trials = sum(len(rows) for rows in runs.values())
    successes = sum(r.success for rows in runs.values() for r in rows)
    return successes / trials if trials else None


def _detectable(trials: int, pooled_rate: float | None) -> float | None:
    """The minimum detectable difference (a fraction, 4 digits) at :data:`ALPHA` and
    :data:`POWER`, or None where ``trials`` per policy cannot detect any difference."""
    if pooled_rate is None:
        return None
    try:
        return round(minimum_detectable_difference(trials, pooled_rate, ALPHA, POWER), 4)
    except ValueError:  # too few trials for any difference to reach POWER
        return None


def verdict(a: str, b: str, only_a: int, only_b: int, p_value: float, scope: str) -> str:
    """One line: who beats whom on ``scope``, or no significant difference."""
    if p_value >= ALPHA or only_a == only_b:
        return f"{a} vs {b}: no significant difference on {scope} (p = {p_value:.3g})"
    winner, loser = (a, b) if only_a > only_b else (b, a)
    return f"{winner} beats {loser} on {scope}, p = {p_value:.3g}"


def format_comparison(comparison: dict) -> str:
    """Markdown: per category, each policy's Suc./Tr. and Wilson interval; then the verdicts."""
    names = list(comparison["policies"])
    header = "| Category | " + " | ".join(names) + " |"
    divider = "| --- | " + " | ".join(":---:" for _ in names) + " |"

    def cell(rate: dict) -> str:
        low, high = rate["wilson95"]
        return f"{rate['successes']} / {rate['trials']} [{100 * low:.0f}–{100 * high:.0f}%]"

    first = comparison["policies"][names[0]]
    lines = [header, divider]
    for category in first["categories"]:
        cells = [cell(comparison["policies"][n]["categories"][category]) for n in names]
        lines.append(f"| {category.capitalize()} | " + " | ".join(cells) + " |")
    lines.append(
        "| **Total** | " + " | ".join(cell(comparison["policies"][n]) for n in names) + " |"
    )
    lines.append("")
    lines.extend(pair["verdict"] for pair in comparison["pairs"])
    lines.append(_detectable_line(comparison))
    return "\n".join(lines) + "\n"


def _detectable_line(comparison: dict) -> str:
    """What the comparison's trial count can detect, in whole percentage points."""
    trials, pooled = comparison["trials"], comparison["pooled_success_rate"]
    difference = comparison["minimum_detectable_difference"]
    test = f"{100 * POWER:.0f}% power, alpha {ALPHA:g}"
    if difference is None:
        return f"with {trials} trials per policy, no difference is likely to be detected ({test})"
    return (
        f"with {trials} trials per policy, a difference smaller than {100 * difference:.0f} "
        f"points (at the pooled rate {100 * pooled:.0f}%) is unlikely to be detected ({test})"
    )
