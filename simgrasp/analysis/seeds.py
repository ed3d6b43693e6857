"""Runs that differ only in seed, summarised as each seed's success rate and mean ± sd.

One run's Wilson interval covers the trial-to-trial spread of that run; running the same
policy, objects and trial count with other seeds shows how much a rate moves from run to
run. :func:`summarize_seeds` takes the runs' :func:`~simgrasp.analysis.report.summarize`
dicts; :func:`check_same_runs` refuses runs that differ in more than their seed, and
:func:`run_seed` names a run folder's seed (:func:`run_seeds` several, all different).
"""

from __future__ import annotations

import json
import statistics
from collections import Counter
from collections.abc import Mapping, Sequence
from pathlib import Path

from simgrasp.analysis.record import TrialRecord
from simgrasp.analysis.run_reader import RUN_FILE
from simgrasp.errors import UserError


def run_seed(run_dir: Path) -> int | str:
    """The seed of ``run_dir``: ``inputs.seed`` of its ``run.json`` (its first draw's, in a run
    of several calibration draws), else the folder's name (folders written before run.json,
    or by callers that did not know the seed)."""
    first_draw = Path(run_dir) / "draw-0"
    path = (first_draw if first_draw.is_dir() else Path(run_dir)) / RUN_FILE
    try:
        seed = json.loads(path.read_text())["inputs"]["seed"]
    except (OSError, ValueError, KeyError, TypeError):
        seed = None
    return seed if isinstance(seed, int) else Path(run_dir).name


def run_seeds(run_dirs: Sequence[Path]) -> list[int | str]:
    """The :func:`run_seed` of each folder.

    Raises:
        UserError: two folders have the same seed (or are the same folder).
    """
    seeds = [run_seed(run_dir) for run_dir in run_dirs]
    for i, seed in enumerate(seeds):
        if seed in seeds[:i]:
            first = run_dirs[seeds.index(seed)]
            raise UserError(
                f"{first} and {run_dirs[i]} both have seed {seed}; give runs that differ in seed"
            )
    return seeds


def check_same_runs(runs: Mapping[str, Sequence[TrialRecord]]) -> None:
    """Check that ``runs`` (run folder -> its rows) share policy, objects and trial count.

    Raises:
        UserError: one line naming the first run that differs from the first run, and how.
    """
    names = list(runs)
    first = names[0]

    def traits(rows: Sequence[TrialRecord]) -> tuple[set[str], set[str], Counter[str]]:
        return {r.policy for r in rows}, {r.object for r in rows}, Counter(r.object for r in rows)

    policies, objects, counts = traits(runs[first])
    for name in names[1:]:
        other_policies, other_objects, other_counts = traits(runs[name])
        if other_policies != policies:
            raise UserError(
                f"runs differ in policy: {first} ran {', '.join(sorted(policies))}, {name} ran "
                f"{', '.join(sorted(other_policies))}; give runs of one policy that differ "
                "only in seed"
            )
        if other_objects != objects:
            only_first = sorted(objects - other_objects)
            only_other = sorted(other_objects - objects)
            raise UserError(
                f"runs differ in objects: only {first} has {', '.join(only_first) or 'none'}, "
                f"only {name} has {', '.join(only_other) or 'none'}; give runs of the same "
                "objects that differ only in seed"
            )
        if other_counts != counts:
            differing = sorted(o for o in objects if counts[o] != other_counts[o])
            obj = differing[0]
            raise UserError(
                f"runs differ in trial count: {obj} has {counts[obj]} trials in {first} and "
                f"{other_counts[obj]} in {name}; give runs with the same --trials (resume the "
                "shorter one)"
            )


def _spread(tallies: Sequence[dict]) -> dict:
    """Each tally's success rate (a fraction), their mean and sample sd (ddof 1; None for one)."""
    rates = [t["successes"] / t["trials"] for t in tallies]
    return {
        "success_rates": rates,
        "mean": statistics.fmean(rates),
        "sd": statistics.stdev(rates) if len(rates) > 1 else None,
    }


def summarize_seeds(summaries: Sequence[dict], seeds: Sequence[int | str]) -> dict:
    """The success rates of runs that differ only in seed, per split, category and overall.

    Args:
        summaries: each run's :func:`~simgrasp.analysis.report.summarize` dict.
        seeds: each run's seed (or label), in the same order.

    Returns:
        ``{"seeds": [...], "overall": S, "splits": {split: S | {"categories": {cat: S}}}}``
        where each ``S`` is ``{"success_rates": [one per seed], "mean": m, "sd": s}``; rates
        are fractions, ``s`` is the sample standard deviation (ddof 1), None with one seed.

    Raises:
        ValueError: no summaries, a count other than the seeds', a seed given twice, or
            summaries whose splits or categories differ.
    """
    if not summaries or len(summaries) != len(seeds):
        raise ValueError(f"need one seed per summary, got {len(summaries)} and {len(seeds)}")
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"seeds must differ, got {list(seeds)}")
    layout = {s: list(summaries[0]["splits"][s]["categories"]) for s in summaries[0]["splits"]}
    for summary in summaries[1:]:
        other = {s: list(summary["splits"][s]["categories"]) for s in summary["splits"]}
        if other != layout:
            raise ValueError(f"summaries differ in splits or categories: {layout} vs {other}")

    splits = {}
    for split, categories in layout.items():
        tallies = [summary["splits"][split] for summary in summaries]
        splits[split] = {
            **_spread(tallies),
            "categories": {c: _spread([t["categories"][c] for t in tallies]) for c in categories},
        }
    return {
        "seeds": list(seeds),
        "overall": _spread([summary["overall"] for summary in summaries]),
        "splits": splits,
    }


def _mean_sd(spread: dict) -> str:
    """``88 ± 4%`` in whole percent; ``88% (one seed)`` without an sd."""
    if spread["sd"] is None:
        return f"{100 * spread['mean']:.0f}% (one seed)"
    return f"{100 * spread['mean']:.0f} ± {100 * spread['sd']:.0f}%"


def _row(label: str, spread: dict) -> str:
    rates = " | ".join(f"{100 * rate:.0f}%" for rate in spread["success_rates"])
    return f"| {label} | {rates} | {_mean_sd(spread)} |"


def format_seed_table(result: dict) -> str:
    """Markdown of :func:`summarize_seeds`: a row per category and split total, then overall;
    a column per seed's success rate, then mean ± sd, in whole percent."""
    seeds = result["seeds"]
    lines = [
        "| Success | " + " | ".join(f"seed {seed}" for seed in seeds) + " | mean ± sd |",
        "| --- | " + " | ".join(":---:" for _ in seeds) + " | :---: |",
    ]
    for split, spread in result["splits"].items():
        for category, category_spread in spread["categories"].items():
            lines.append(_row(f"{split.capitalize()}: {category.capitalize()}", category_spread))
        lines.append(_row(f"**{split.capitalize()} total**", spread))
    lines.append(_row("**Overall**", result["overall"]))
    return "\n".join(lines) + "\n"
