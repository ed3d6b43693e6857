"""Checkpoints compared by whether their held-out top-1 holds in simulation, image by image.

Reads the rows that ``simgrasp eval --simulate`` wrote (``holds`` per image) for two
checkpoints on the same images and prints, per pair, how many top-1s held for each, how
many held for one only, and the exact McNemar p-value. Usage, from the repository root:

    python scripts/results/dense_labels/simulated_pairs.py
"""

from __future__ import annotations

import json
from pathlib import Path

from simgrasp.analysis.stats import mcnemar_exact, wilson_interval

HERE = Path(__file__).resolve().parents[3] / "results" / "dense_labels"
#: Checkpoints whose rows are in another folder (the rest are here, on sim_v4's test images
#: with the free gripper before 104f96f); ``shipped`` and ``ft_v5``: on sim_v5's (the same
#: images, labelled and executed by the free gripper of 104f96f).
FOLDERS = {
    "lifted20": HERE.parent / "lifted_labels",
    "shipped": HERE.parent / "label_physics" / "ft_v5",
    "ft_v5": HERE.parent / "label_physics" / "ft_v5",
}
PAIRS = [
    ("default", "previous", "image"),
    ("default", "previous", "object"),
    ("default", "retrain", "object"),
    ("default", "ft_dense60", "image"),
    ("default", "ft_dense60", "object"),
    ("default", "lifted20", "image"),
    ("default", "lifted20", "object"),
    ("shipped", "ft_v5", "image"),
    ("shipped", "ft_v5", "object"),
]


def holds(name: str, split: str) -> dict[int, bool]:
    folder = FOLDERS.get(name, HERE)
    lines = (folder / f"rows_{name}_{split}.jsonl").read_text().splitlines()
    return {row["image_id"]: bool(row["holds"]) for row in map(json.loads, lines)}


def cell(k: int, n: int) -> str:
    """``k`` of ``n`` with its share and Wilson 95 % interval."""
    low, high = wilson_interval(k, n)
    return f"{k} ({100 * k / n:.1f} %, {100 * low:.0f}–{100 * high:.0f} %)"


def main() -> None:
    print("| split | A | B | images | A held | B held | A only | B only | p (exact McNemar) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for a, b, split in PAIRS:
        ha, hb = holds(a, split), holds(b, split)
        assert ha.keys() == hb.keys()
        n = len(ha)
        only_a = sum(ha[i] and not hb[i] for i in ha)
        only_b = sum(hb[i] and not ha[i] for i in ha)

        p = mcnemar_exact(only_a, only_b)
        print(
            f"| {split} | {a} | {b} | {n} | {cell(sum(ha.values()), n)} "
            f"| {cell(sum(hb.values()), n)} | {only_a} | {only_b} | {p:.3g} |"
        )


if __name__ == "__main__":
    main()
