"""How often the pooled rate of many runs lies inside each run's 95 % interval over its
calibration draws (``draws.json``), beside the Wilson interval that treats every trial as
independent.

    python scripts/results/calibration_draws/coverage.py results/main/default \
        results/calibration_draws/seed-* --out results/calibration_draws/coverage.md
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from simgrasp.analysis.draws import DRAWS_FILE
from simgrasp.analysis.stats import wilson_interval


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", type=Path, nargs="+", help="run folders with a draws.json")
    parser.add_argument("--out", type=Path, required=True, help="the Markdown table to write")
    args = parser.parse_args()
    runs = {run: json.loads((run / DRAWS_FILE).read_text())["overall"] for run in args.runs}
    successes = sum(r["successes"] for r in runs.values())
    trials = sum(r["trials"] for r in runs.values())
    pooled = successes / trials
    lines = [
        f"Pooled over {len(runs)} runs: {successes} / {trials} = {100 * pooled:.2f} %.",
        "",
        "| run | Suc./Tr. | 95 % over draws | covers | Wilson 95 % (trials independent) "
        "| covers |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    covered = {"draws": 0, "wilson": 0}
    for run, rates in runs.items():
        low, high = rates["interval95"]
        w_low, w_high = wilson_interval(rates["successes"], rates["trials"])
        inside = low <= pooled <= high
        inside_wilson = w_low <= pooled <= w_high
        covered["draws"] += inside
        covered["wilson"] += inside_wilson
        lines.append(
            f"| {run} | {rates['successes']} / {rates['trials']} "
            f"| {100 * low:.1f}–{100 * high:.1f} % | {'yes' if inside else 'no'} "
            f"| {100 * w_low:.1f}–{100 * w_high:.1f} % | {'yes' if inside_wilson else 'no'} |"
        )
    lines += [
        "",
        f"The pooled rate lies inside {covered['draws']} of {len(runs)} intervals over draws and "
        f"{covered['wilson']} of {len(runs)} Wilson intervals.",
    ]
    args.out.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
