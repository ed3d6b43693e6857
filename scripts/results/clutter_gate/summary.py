"""The clutter gate on the checkpoint ladder: each rung judged against the shipped detector
scene by scene, as ``simgrasp regress --protocol clutter`` judges it, on the first 20 scenes
of each compare (the CI baseline's size) and on all of them.

Scene ``i`` of a seed's list is the same scene however many the list holds (its objects and
poses derive from the seed and ``i``), so the first 20 scenes of a 40-scene compare are the
20-scene list's.

    python scripts/results/clutter_gate/summary.py runs/clutter_gate results/clutter_gate
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from simgrasp.analysis.clutter_compare import SceneOutcome, scene_outcomes
from simgrasp.analysis.clutter_regression import judge_scenes
from simgrasp.analysis.draws import read_run
from simgrasp.analysis.regression import ALPHA

BASELINE = "default"
RUNGS = ("noise-0.002", "noise-0.1", "noise-0.13", "noise-0.16")
SCENE_COUNTS = (20, 40)


def first_scenes(scenes: dict[str, SceneOutcome], count: int) -> dict[str, SceneOutcome]:
    """The scenes of index below ``count`` (ids ``<arrangement>-<index>``)."""
    return {s: o for s, o in scenes.items() if int(s.rsplit("-", 1)[1]) < count}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", type=Path, help="the folder of <arrangement>-s<seed> compares")
    parser.add_argument("out", type=Path)
    args = parser.parse_args()
    verdicts = []
    for folder in sorted(args.runs.glob("*-s*")):
        if not (folder / "compare.json").is_file():
            continue  # a compare still running
        arrangement, seed = folder.name.rsplit("-s", 1)
        scenes = {p: scene_outcomes(read_run(folder / p)) for p in (BASELINE, *RUNGS)}
        for count in SCENE_COUNTS:
            base = first_scenes(scenes[BASELINE], count)
            for rung in RUNGS:
                candidate = first_scenes(scenes[rung], count)
                verdict = judge_scenes(candidate, base, ALPHA)
                differences = [candidate[s].percent_cleared - base[s].percent_cleared for s in base]
                verdicts.append(
                    {
                        "arrangement": arrangement,
                        "seed": int(seed),
                        "scene_list": count,
                        "rung": rung,
                        **verdict.to_dict(),
                        "sd_of_differences": float(np.std(differences, ddof=1)),
                    }  # fmt: skip
                )
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "gate.json").write_text(json.dumps(verdicts, indent=1) + "\n")
    lines = [
        "# The clutter gate on the checkpoint ladder",
        "",
        "Each rung of `scripts/results/ladder/make_ladder.py` judged against the shipped",
        "detector on the same clutter scenes, as `simgrasp regress --protocol clutter` judges",
        f"it (one-sided sign test on scenes cleared less against more, alpha {ALPHA:g}), at",
        "seeds 0-2, on each seed's first 20 scenes (the CI baseline's size) and first 40.",
        "Made by `bash scripts/results/clutter_gate/run.sh`; every verdict in `gate.json`.",
        "",
        "| arrangement | scenes listed | rung | flagged | mean change [points cleared per scene] "
        "| scenes lost : gained, mean | objects cleared, rung : shipped "
        "| sd of per-scene differences [points], per list |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for arrangement in ("pile", "packed"):
        for count in SCENE_COUNTS:
            for rung in RUNGS:
                rows = [
                    v for v in verdicts
                    if (v["arrangement"], v["scene_list"], v["rung"]) == (arrangement, count, rung)
                ]  # fmt: skip
                if not rows:
                    continue
                flagged = sum(not v["passed"] for v in rows)
                lines.append(
                    f"| {arrangement} | {count} | {rung} | {flagged} of {len(rows)} | "
                    f"{np.mean([v['change'] for v in rows]):+.1f} | "
                    f"{np.mean([v['losses'] for v in rows]):.1f} : "
                    f"{np.mean([v['gains'] for v in rows]):.1f} | "
                    f"{sum(v['cleared'] for v in rows)} : "
                    f"{sum(v['baseline_cleared'] for v in rows)} of "
                    f"{sum(v['objects'] for v in rows)} | "
                    + ", ".join(f"{v['sd_of_differences']:.0f}" for v in rows)
                    + " |"
                )
    (args.out / "gate.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
