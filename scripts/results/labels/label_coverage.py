"""How often a grasp that worked matches a ground-truth label (issue 13, item 1).

For every committed run named below: of the trials that succeeded, the share whose executed
rectangle matches one of the view's ground-truth rectangles under the paper's metric
(Jaccard > 0.25 and angle < 30°; the row's ``detection_ok``), overall and per object. A
working grasp that matches no label is one the labels miss: the metric then counts a good
detection as wrong. Run from the repository root: ``python scripts/results/labels/label_coverage.py``;
it prints Markdown (committed as ``label_coverage.md``). The runs it reads left the tree after
673a4d1: ``git show 673a4d1:results/paper/oracle/trials.jsonl`` (and so on).
"""

from __future__ import annotations

import json
from collections import defaultdict
from pathlib import Path

RUNS = ["paper/oracle", "paper/default", "paper/pca", "ideal/default", "ideal/pca", "heldout/default", "heldout/pca"]
RESULTS = Path(__file__).resolve().parents[3] / "results"


def coverage(run: str) -> tuple[dict[str, list[int]], int, int]:
    per_object: dict[str, list[int]] = defaultdict(lambda: [0, 0])
    for line in (RESULTS / run / "trials.jsonl").read_text().splitlines():
        row = json.loads(line)
        if row["success"]:
            per_object[row["object"]][0] += 1
            per_object[row["object"]][1] += bool(row.get("detection_ok"))
    successes = sum(v[0] for v in per_object.values())
    matched = sum(v[1] for v in per_object.values())
    return per_object, successes, matched


def main() -> None:
    print("| run | successful trials | matching a label | share | objects below 95 % (matched / successful) |")
    print("|---|---|---|---|---|")
    for run in RUNS:
        per_object, successes, matched = coverage(run)
        below = sorted(
            (v[1] / v[0], name, v) for name, v in per_object.items() if v[1] < 0.95 * v[0]
        )
        listed = ", ".join(f"{name} {v[1]}/{v[0]}" for _, name, v in below)
        print(f"| `{run}` | {successes} | {matched} | {100 * matched / successes:.1f} % | {listed} |")


if __name__ == "__main__":
    main()
