"""Comparing policies that ran the identical trial list: rates, intervals, paired tests.

Every policy's rows are paired by ``(object, trial)`` (same object, pose, seed and
calibration draw; a pair whose seed, protocol or draw differ is refused). Success rates get
Wilson 95 % intervals, per category and per object; each pair of policies gets an exact
McNemar test on the discordant pairs pooled over every draw, the discordant counts of each
draw and whether the draws agree on the sign of the difference, and a one-line verdict.
The trials where the policies disagree are listed (object, trial, each outcome and its
failure reason). A last line says how small a difference the trial count can detect
(:func:`~simgrasp.analysis.stats.minimum_detectable_difference` at the pooled success rate),
so that "no significant difference" is read as "none this large".
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from itertools import combinations
from pathlib import Path

from simgrasp.analysis.draws import draw_folder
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
        for key in keys:
            first, other = keyed[names[0]][key], keyed[name][key]
            if _trial_identity(first) != _trial_identity(other):
                raise ValueError(
                    f"{name}'s {key[0]} #{key[1]} ran with other inputs than {names[0]}'s "
                    f"(seed, protocol, calibration draw: {_trial_identity(other)} against "
                    f"{_trial_identity(first)}); cannot pair them"
                )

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

    objects = sorted({row.object for row in runs[names[0]]})
    for name, rows in runs.items():
        policies[name]["objects"] = {o: _rate([r for r in rows if r.object == o]) for o in objects}

    draws = sorted({_draw(row) for row in runs[names[0]]})
    pairs = []
    for a, b in combinations(names, 2):
        per_draw = [_discordant(keyed[a], keyed[b], [k for k in keys if _draw(keyed[a][k]) == d])
                    for d in draws]  # fmt: skip
        only_a, only_b = sum(x for x, _ in per_draw), sum(y for _, y in per_draw)
        p = mcnemar_exact(only_a, only_b)
        sign = (only_a > only_b) - (only_a < only_b)
        pairs.append(
            {
                "a": a,
                "b": b,
                "only_a_succeeded": only_a,
                "only_b_succeeded": only_b,
                "p_value": p,
                "draws": [{"draw": d, "only_a": x, "only_b": y}
                          for d, (x, y) in zip(draws, per_draw, strict=True)],
                "draws_agreeing_on_sign": sum(((x > y) - (x < y)) == sign for x, y in per_draw),
                "verdict": verdict(a, b, only_a, only_b, p, scope),
            }
        )  # fmt: skip
    trials = len(keys)
    pooled = _pooled_rate(runs)
    return {
        "scope": scope,
        "trials": trials,
        "policies": policies,
        "pairs": pairs,
        "pooled_success_rate": pooled,
        "minimum_detectable_difference": _detectable(trials, pooled),
        "disagreements": _disagreements(keyed, sorted(keys)),
    }


def _trial_identity(row: TrialRecord) -> tuple:
    """What two paired rows must share: the trial's seed, protocol and calibration draw."""
    return row.seed, row.protocol, _draw(row)


def _draw(row: TrialRecord) -> int:
    return row.calibration_draw or 0


def _discordant(
    a: dict[tuple[str, int], TrialRecord], b: dict[tuple[str, int], TrialRecord], keys: list
) -> tuple[int, int]:
    """Trials of ``keys`` only ``a`` succeeded on, and only ``b``."""
    return (
        sum(a[k].success and not b[k].success for k in keys),
        sum(b[k].success and not a[k].success for k in keys),
    )


def _disagreements(keyed: dict[str, dict[tuple[str, int], TrialRecord]], keys: list) -> list:
    """Every trial whose outcome is not the same for all policies: object, trial, draw and
    each policy's success and failure reason (and media, :func:`_trial_outcome`)."""
    found = []
    for key in keys:
        rows = {name: outcomes[key] for name, outcomes in keyed.items()}
        if len({row.success for row in rows.values()}) > 1:
            found.append(
                {
                    "object": key[0],
                    "trial": key[1],
                    "draw": _draw(next(iter(rows.values()))),
                    "outcomes": {name: _trial_outcome(name, row) for name, row in rows.items()},
                }
            )
    return found


def _trial_outcome(label: str, row: TrialRecord) -> dict:
    """One policy's outcome of a trial; with ``--save-media``, its ``media`` stem relative
    to the comparison's folder (``<label>[/draw-k]/media/<stem>``: ``.png``, ``.mp4``)."""
    outcome: dict = {
        "success": row.success,
        "failure": None if row.failure is None else row.failure.value,
    }
    if row.media is not None:
        run = Path(label) if row.calibration_draw is None else draw_folder(Path(label), _draw(row))
        outcome["media"] = str(run / row.media)
    return outcome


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
    for pair in comparison["pairs"]:
        lines.append(pair["verdict"])
        if len(pair["draws"]) > 1:
            counts = ", ".join(f"{d['only_a']}:{d['only_b']}" for d in pair["draws"])
            lines.append(
                f"  over {len(pair['draws'])} calibration draws ({pair['a']}-only : "
                f"{pair['b']}-only per draw: {counts}), {pair['draws_agreeing_on_sign']} agree "
                "on the sign of the pooled difference"
            )
    lines.append(_detectable_line(comparison))
    lines += ["", "Per object:", "", "| Object | " + " | ".join(names) + " |", divider]
    for name in first["objects"]:
        cells = [_count(comparison["policies"][n]["objects"][name]) for n in names]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines += ["", f"Trials where the policies disagree ({len(comparison['disagreements'])}):", ""]
    lines += ["| Object | Trial | Draw | " + " | ".join(names) + " |",
              "| --- | ---: | ---: | " + " | ".join("---" for _ in names) + " |"]  # fmt: skip
    for row in comparison["disagreements"]:
        cells = [_outcome(row["outcomes"][n]) for n in names]
        lines.append(
            f"| {row['object']} | {row['trial']} | {row['draw']} | " + " | ".join(cells) + " |"
        )
    return "\n".join(lines) + "\n"


def _count(rate: dict) -> str:
    return f"{rate['successes']} / {rate['trials']}"


def _outcome(outcome: dict) -> str:
    """``success`` or the failure, linked to the trial's picture when it has one."""
    text = "success" if outcome["success"] else str(outcome["failure"])
    return f"[{text}]({outcome['media']}.png)" if "media" in outcome else text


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
