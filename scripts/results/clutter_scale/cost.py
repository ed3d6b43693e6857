"""Where a clutter attempt's time goes: each policy's mean seconds per attempt in each timed
phase of the trial (the rows' ``timings``: render, policy, grasp point, the arm's motion
phases), and each phase's share of the attempt. A markdown table on stdout.

The timings are the runs' own wall-clock laps (``simgrasp/phase_timer.py``) on whatever
machine ran them and beside whatever else ran there, so the shares say where the time goes
and the seconds are no benchmark. Scene set-up and the settling between attempts are outside
the attempts' timers.

    python scripts/results/clutter_scale/cost.py runs/clutter_scale/pile-s0 > results/clutter_scale/cost.md
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict
from pathlib import Path

#: The policies of the runs at scale, in their table order.
POLICIES = ("oracle", "pca", "default", "ggcnn")


def phase_means(trials: Path) -> tuple[int, dict[str, float]]:
    """``(attempts, phase -> mean seconds per attempt)`` of a run's ``trials.jsonl``."""
    rows = [json.loads(line) for line in trials.read_text().splitlines() if line.strip()]
    sums: dict[str, float] = defaultdict(float)
    for row in rows:
        for phase, seconds in row["timings"].items():
            sums[phase] += seconds
    return len(rows), {phase: total / len(rows) for phase, total in sums.items()}


def main(compare_dir: str) -> None:
    folder = Path(compare_dir)
    runs = {p: phase_means(folder / p / "trials.jsonl") for p in POLICIES}
    phases = sorted(
        {phase for _, means in runs.values() for phase in means if phase != "total"},
        key=lambda phase: -runs["default"][1].get(phase, 0.0),
    )
    print(f"Seconds per attempt by phase in `{folder.name}` (share of the attempt's total)\n")
    print("| phase | " + " | ".join(POLICIES) + " |")
    print("|---|" + "---|" * len(POLICIES))
    for phase in [*phases, "total"]:
        cells = []
        for policy in POLICIES:
            means = runs[policy][1]
            seconds = means.get(phase, 0.0)
            cells.append(f"{seconds:.3f} s ({100 * seconds / means['total']:.0f} %)")
        print(f"| {phase} | " + " | ".join(cells) + " |")
    print("| attempts | " + " | ".join(str(runs[p][0]) for p in POLICIES) + " |")
    print(
        "\nThe runs' own wall-clock laps on the machine that ran them, beside other work: the "
        "shares say where the time goes; the seconds are no benchmark. Scene set-up and the "
        "settling between attempts are outside these timers. `execute_*` is the arm's "
        "simulated motion (MuJoCo steps with the controller), `render` the head camera's "
        "RGB-D frame, `policy` the policy's call (the oracle's verifies candidates by "
        "simulating them)."
    )


if __name__ == "__main__":
    main(*sys.argv[1:])
