"""Comparing policies that ran the identical trial list: rates, intervals, paired tests.

Every policy's rows are paired by ``(object, trial)`` (same object, pose and seed). Success
rates get Wilson 95 % intervals; each pair of policies gets an exact McNemar test on the
discordant pairs, and a one-line verdict.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from itertools import combinations

from simgrasp.analysis.record import TrialRecord
from simgrasp.analysis.report import CATEGORY_ORDER
from simgrasp.analysis.stats import mcnemar_exact, wilson_interval

#: Significance level of the verdicts.
ALPHA = 0.05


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
    return {"scope": scope, "trials": len(keys), "policies": policies, "pairs": pairs}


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
    return "\n".join(lines) + "\n"
