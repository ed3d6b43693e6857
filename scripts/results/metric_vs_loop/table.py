"""Two held-out metrics against the closed loop, over the committed detector checkpoints.

For each checkpoint: its rectangle-metric top-1 and its executed top-1 on the 307 images of
``images.json`` (``eval_<name>.json``, written by ``run.sh``), and its successes in its
committed `paper` run (240 trials, the same trial list for all). Spearman's rank correlation
(average ranks for ties) of each metric with the `paper` successes says which metric orders
the checkpoints as the loop does. Its inputs (the eval JSON, the checkpoints and `paper` runs
named below) left the tree after 673a4d1:
``git show 673a4d1:results/metric_vs_loop/eval_shipped.json`` (and so on).

Usage (from the repository root):

    python scripts/results/metric_vs_loop/table.py --list     # name and checkpoint, one a line
    python scripts/results/metric_vs_loop/table.py --out results/metric_vs_loop/table.md
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from scipy.stats import spearmanr

from simgrasp.analysis.report import read_trials

HERE = Path("results/metric_vs_loop")
RETRAIN_V5 = Path("results/retrain-sim_v5_13500")
CAPACITY = Path("results/capacity-mobilenet_v3_large")
#: name -> (checkpoint, its `paper` run folder)
CHECKPOINTS = {
    "shipped": (Path("policies/default.pt"), Path("results/paper/default")),
    **{
        f"retrain_v5_leg{leg}": (RETRAIN_V5 / f"leg{leg}.pt", RETRAIN_V5 / f"paper_leg{leg}")
        for leg in (1, 2, 3, 4)
    },
    "retrain_v4": (
        Path("results/retrain-sim_v4_13500/checkpoint.pt"),
        Path("results/retrain-sim_v4_13500/paper-after-fix"),
    ),
    "ft_v5": (
        Path("results/label_physics/ft_v5/ft_v5.pt"),
        Path("results/label_physics/ft_v5/paper"),
    ),
    "ft_dense60": (
        Path("results/dense_labels/ft_dense60/ft_dense60.pt"),
        Path("results/dense_labels/ft_dense60/paper"),
    ),
    "lifted20": (Path("results/lifted_labels/lifted20.pt"), Path("results/lifted_labels/paper")),
    "large_leg1": (CAPACITY / "leg1.pt", CAPACITY / "paper_leg1"),
    "large_leg2": (CAPACITY / "leg2.pt", CAPACITY / "paper_leg2"),
    "small_control": (CAPACITY / "control_small.pt", CAPACITY / "paper_control_small"),
}


def spearman(a: list[float], b: list[float]) -> float:
    """Spearman's rho (ties given their average rank)."""
    return float(spearmanr(a, b).statistic)


def table() -> str:
    lines = [
        "| checkpoint | rectangle top-1 (J 0.25), 307 images | executed top-1 held | "
        "`paper` successes / 240 |",
        "|---|---|---|---|",
    ]
    rectangle, executed, loop = [], [], []
    for name, (_, paper) in CHECKPOINTS.items():
        result = json.loads((HERE / f"eval_{name}.json").read_text())
        top1 = 100 * result["tables"]["jaccard"]["0.25"]
        held = result["simulated"]["held"]
        successes = sum(record.success for record in read_trials(paper))
        rectangle.append(top1)
        executed.append(held)
        loop.append(successes)
        lines.append(f"| {name} | {top1:.1f} % | {held} / {result['images']} | {successes} |")
    lines += [
        "",
        f"Spearman's rho with the `paper` successes over {len(loop)} checkpoints: rectangle "
        f"top-1 {spearman(rectangle, loop):+.2f}, executed top-1 {spearman(executed, loop):+.2f} "
        f"(rectangle against executed: {spearman(rectangle, executed):+.2f}).",
    ]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--list", action="store_true", help="print name and checkpoint")
    parser.add_argument("--out", type=Path, help="write the Markdown table here too")
    args = parser.parse_args()
    if args.list:
        for name, (checkpoint, _) in CHECKPOINTS.items():
            print(name, checkpoint)
        return
    text = table()
    print(text)
    if args.out is not None:
        args.out.write_text(text)


if __name__ == "__main__":
    main()
