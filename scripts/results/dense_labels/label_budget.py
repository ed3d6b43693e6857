"""Top-1 accuracy against how many verified candidates label each held-out image.

The rows of ``simgrasp eval --rows`` on the relabelled held-out images (``simgrasp relabel``,
up to 120 candidates verified per image, the dataset's own 20 first) hold, per image, the
top-1's angle difference and Jaccard index with every positive label. For a budget of ``n``
tried candidates an image keeps a random ``n`` of its tried candidates (positives and
negatives alike, as a dataset verifying ``n`` would); its top-1 is correct if it matches a
kept positive (Jaccard > 0.25, angle < 30 deg), and an image keeping no positive is not
scored. Each budget is averaged over ``DRAWS`` draws; ``stored`` is the dataset's own labels
exactly (it reproduces ``eval`` on the original images). If the accuracy stops rising well
before 120, the labels are dense enough for the metric.

Usage, from the repository root:

    python scripts/results/dense_labels/label_budget.py IMAGES.jsonl ROWS.jsonl [ROWS.jsonl ...]

(``IMAGES.jsonl``: the relabelling's per-image records, ``OUT/images.jsonl``)

prints a Markdown table, one line per rows file. The inputs of ``label_budget.md``
(``results/dense_labels/images.jsonl``, ``rows_*.jsonl``) left the tree after 673a4d1:
``git show 673a4d1:results/dense_labels/images.jsonl`` (and so on).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

BUDGETS = (20, 40, 60, 80, 100, 120)
DRAWS = 20
ANGLE_DEG, JACCARD = 30.0, 0.25


def image_infos(images_jsonl: Path) -> dict[int, dict]:
    """Image number -> its relabelling record (``OUT/images.jsonl`` of ``simgrasp relabel``)."""
    infos = (json.loads(line) for line in images_jsonl.read_text().splitlines())
    return {info["image_id"]: info for info in infos}


def matches(row: dict) -> np.ndarray:
    """Per positive label of the row: whether the top-1 matches it."""
    angle, jaccard = np.asarray(row["angle_difference_deg"]), np.asarray(row["jaccard"])
    return (angle < ANGLE_DEG) & (jaccard > JACCARD)


def metric_at(
    rows: list[dict], infos: dict[int, dict], budget: int, seed: int
) -> tuple[float, float]:
    """(accuracy, label coverage) with ``budget`` tried candidates kept per image: coverage
    is the share of the scored images whose top-1 held in simulation (the rows' ``holds``)
    that the metric counts correct."""
    rng = np.random.default_rng(seed)
    correct, held_correct = [], []
    for row in rows:
        info, hit = infos[row["image_id"]], matches(row)
        kept = rng.permutation(info["n_tried"])[:budget]
        kept_positives = kept[kept < info["n_positive"]]  # the positives are listed first
        if len(kept_positives):
            correct.append(bool(hit[kept_positives].any()))
            if row.get("holds"):
                held_correct.append(correct[-1])
    return float(np.mean(correct)), float(np.mean(held_correct)) if held_correct else np.nan


def stored_metric(rows: list[dict], infos: dict[int, dict]) -> tuple[float, float]:
    """(accuracy, label coverage) against the dataset's own labels (the first
    ``n_positive_stored`` positives of each row)."""
    scored = [r for r in rows if infos[r["image_id"]]["n_positive_stored"]]
    correct = [bool(matches(r)[: infos[r["image_id"]]["n_positive_stored"]].any()) for r in scored]
    held = [c for c, r in zip(correct, scored, strict=True) if r.get("holds")]
    return float(np.mean(correct)), float(np.mean(held)) if held else np.nan


def main(images_jsonl: Path, rows_files: list[Path]) -> None:
    infos = image_infos(images_jsonl)
    print(
        "Top-1 accuracy % (label coverage %: of the top-1s that held in simulation, the "
        "share counted correct) per candidates tried per image\n"
    )
    budgets = " | ".join(f"{b} tried" for b in BUDGETS)
    print(f"| rows | images | stored (20 tried) | {budgets} |")
    print("|---|---|---|" + "---|" * len(BUDGETS))
    for path in rows_files:
        rows = [json.loads(line) for line in path.read_text().splitlines()]
        cells = []
        for budget in BUDGETS:
            accuracy, coverage = np.mean(
                [metric_at(rows, infos, budget, seed) for seed in range(DRAWS)], axis=0
            )
            cells.append(f"{100 * accuracy:.1f} ({100 * coverage:.1f})")
        accuracy, coverage = stored_metric(rows, infos)
        stored = f"{100 * accuracy:.1f} ({100 * coverage:.1f})"
        print(f"| `{path.name}` | {len(rows)} | {stored} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(Path(sys.argv[1]), [Path(p) for p in sys.argv[2:]])
