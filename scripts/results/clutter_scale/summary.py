"""Clutter at scale: each policy's rates as mean ± sd over seeds, and each pair's paired
difference per seed, from the compares of ``run.sh`` (``<arrangement>-s<seed>`` folders).

Per seed (its own scene list and calibration draw) and policy: the success rate per attempt
and the percent of the objects on the tables that were cleared; the mean and the sample sd
of those over seeds, as VGN and GIGA report theirs. Per pair and seed: the mean paired
difference of percent cleared per scene with its paired-bootstrap interval, and the
Wilcoxon signed-rank p and the smallest mean difference the seed's scenes detect at 80 %
power (:func:`simgrasp.analysis.clutter_compare.compare_clutter_runs`);
and over seeds, the mean ± sd of those per-seed differences (the scenes of one seed share its
calibration draw, so the seed, not the scene, is the unit there). Only compares whose every
policy finished every scene are counted (``--partial`` counts the scenes all the
``--policies`` finished). A compare whose rows are not in RUNS is read from its
``compare.json`` committed under OUT (its pairs turned to this script's order: a − b is
minus b − a, its interval mirrored). Each finished compare of RUNS is copied into OUT (its
``compare.json`` and ``compare.md``, each policy's ``summary.json`` and ``table.md``; the
rows stay in RUNS).

    python scripts/results/clutter_scale/summary.py runs/clutter_scale results/clutter_scale
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from itertools import combinations
from pathlib import Path

import numpy as np

from simgrasp.analysis.clutter_compare import compare_clutter_runs, find_pair, scene_outcomes
from simgrasp.analysis.draws import read_run

POLICIES = ("oracle", "default", "pca", "ggcnn")
NAMES = {"default": "shipped detector", "ggcnn": "GG-CNN", "pca": "pca", "oracle": "oracle"}


def common_scenes(folder: Path, policies: tuple[str, ...]) -> dict[str, list]:
    """Each policy's rows of the scenes every policy of ``folder`` finished."""
    rows = {p: read_run(folder / p) for p in policies}
    shared = set.intersection(*(set(scene_outcomes(r)) for r in rows.values()))
    return {p: [r for r in rows[p] if r.scene["id"] in shared] for p in policies}


def oriented(comparison: dict, policies: tuple[str, ...]) -> dict:
    """``comparison`` (a ``compare.json``) with its pairs as (a, b) in the order of
    ``policies``, a before b (:func:`~simgrasp.analysis.clutter_compare.find_pair`)."""
    pairs = [find_pair(comparison, a, b) for a, b in combinations(policies, 2)]
    return {**comparison, "pairs": pairs}


def _mean_sd(values: list[float]) -> str:
    """``mean ± sd %`` over seeds (the sample sd); the one seed's value alone."""
    if len(values) == 1:
        return f"{values[0]:.1f} % (one seed)"
    return f"{np.mean(values):.1f} ± {np.std(values, ddof=1):.1f} %"


def _over_seeds(by_seed: dict[int, dict], seeds: list[int]) -> list[str]:
    """Markdown: each pair's per-seed mean difference as mean ± sd over ``seeds``, and in how
    many seeds it is positive."""
    lines = [
        "",
        "| pair (a − b), over seeds | points cleared per scene, mean ± sd of the seeds' means "
        "| seeds where a cleared more on the mean |",
        "|---|---|---|",
    ]
    for index, pair in enumerate(by_seed[seeds[0]]["pairs"]):
        means = [by_seed[s]["pairs"][index]["mean_difference_percent_cleared"] for s in seeds]
        spread = f" ± {np.std(means, ddof=1):.1f}" if len(means) > 1 else " (one seed)"
        lines.append(
            f"| {NAMES[pair['a']]} − {NAMES[pair['b']]} | {np.mean(means):+.1f}{spread} | "
            f"{sum(m > 0 for m in means)} of {len(means)} |"
        )
    return lines


def copy_finished(runs: Path, out: Path) -> None:
    """Copy each finished compare of ``runs`` into ``out`` (the module docstring says what)."""
    for folder in (f for f in runs.glob("*-s*") if (f / "compare.json").is_file()):
        files = [folder / "compare.json", folder / "compare.md"]
        files += [p / n for p in folder.iterdir() for n in ("summary.json", "table.md")]
        for source in (f for f in files if f.is_file()):
            target = out / source.relative_to(runs)
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(source, target)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", type=Path)
    parser.add_argument("out", type=Path)
    parser.add_argument("--scenes", type=int, default=110, help="scenes listed per compare")
    parser.add_argument("--partial", action="store_true", help="count unfinished compares")
    parser.add_argument("--policies", nargs="+", choices=POLICIES, default=list(POLICIES))
    args = parser.parse_args()
    policies = tuple(args.policies)
    comparisons: dict[str, dict[int, dict]] = {}
    names = sorted({f.name for root in (args.runs, args.out) for f in root.glob("*-s*")})
    for name in names:
        arrangement, seed = name.rsplit("-s", 1)
        folder, committed = args.runs / name, args.out / name / "compare.json"
        with_rows = all((folder / p / "trials.jsonl").is_file() for p in policies)
        if with_rows and ((folder / "compare.json").is_file() or args.partial):
            comparison = compare_clutter_runs(
                common_scenes(folder, policies), f"{arrangement}, seed {seed}"
            )
        elif committed.is_file():
            comparison = oriented(json.loads(committed.read_text()), policies)
        else:
            continue
        comparisons.setdefault(arrangement, {})[int(seed)] = comparison
    args.out.mkdir(parents=True, exist_ok=True)
    copy_finished(args.runs, args.out)
    lines = [
        "# Clutter at scale",
        "",
        f"{args.scenes} scenes listed per arrangement and seed (a scene where fewer than 3 objects",
        "come to rest is skipped, the same for every policy), each seed its own scene list and",
        "calibration draw; every policy faces the identical scenes. Mean ± sd over seeds of",
        "each seed's rate; made by `bash scripts/results/clutter_scale/run.sh` and",
        f"`python scripts/results/clutter_scale/summary.py {' '.join(sys.argv[1:])}`",
        "(`--partial`: the compares still running are counted on the scenes every listed",
        "policy finished); every figure in `scale.json`.",
        "",
    ]
    record: dict = {}
    for arrangement, by_seed in comparisons.items():
        seeds = sorted(by_seed)
        record[arrangement] = {"seeds": seeds, "comparisons": by_seed}
        scenes = sum(by_seed[s]["scenes"] for s in seeds)
        lines += [
            f"## {arrangement}: seeds {', '.join(map(str, seeds))} ({scenes} scenes)",
            "",
            "| policy | success per attempt, mean ± sd | objects cleared, mean ± sd | "
            "attempts : successes : objects, all seeds |",
            "|---|---|---|---|",
        ]
        for policy in policies:
            rates = [by_seed[s]["policies"][policy] for s in seeds]
            success = [100 * r["success_rate"] for r in rates]
            cleared = [r["percent_cleared"] for r in rates]
            lines.append(
                f"| {NAMES[policy]} | {_mean_sd(success)} | {_mean_sd(cleared)} | "
                f"{sum(r['attempts'] for r in rates)} : {sum(r['successes'] for r in rates)} : "
                f"{sum(r['objects'] for r in rates)} |"
            )
        lines += [
            "",
            "| pair (a − b) | seed | mean difference, points cleared per scene [95 % bootstrap] "
            "| scenes a : b cleared more | Wilcoxon p | detectable at 80 % power |",
            "|---|---|---|---|---|---|",
        ]
        for index in range(len(by_seed[seeds[0]]["pairs"])):
            for seed in seeds:
                p = by_seed[seed]["pairs"][index]
                low, high = p["bootstrap95"]
                lines.append(
                    f"| {NAMES[p['a']]} − {NAMES[p['b']]} | {seed} | "
                    f"{p['mean_difference_percent_cleared']:+.1f} [{low:+.1f}, {high:+.1f}] | "
                    f"{p['scenes_a_cleared_more']} : {p['scenes_b_cleared_more']} | "
                    f"p = {p['wilcoxon_p']:.2g} | {p['detectable_mean_difference']:.1f} points |"
                )
        lines += _over_seeds(by_seed, seeds)
        lines.append("")
    (args.out / "scale.json").write_text(json.dumps(record, indent=1) + "\n")
    (args.out / "scale.md").write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
