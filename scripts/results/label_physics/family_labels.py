"""Positive labels per training family in two datasets of the same images, labelled by two
free grippers: ``sim_v4`` (before 104f96f: lift 10 cm, success at 8 cm) and ``sim_v5`` (the
same command at 104f96f: the execution's lift, hold and threshold).

Both are ``simgrasp dataset --images 2000 --objects 120 --seed 4``: image *i* and its drawn
candidates depend only on (seed, *i*), so the rectangles tried are the same and only their
outcomes differ. Reads each dataset's ``images.jsonl`` and prints a Markdown table (written
with ``--out``). Usage, from the repository root:

    python scripts/results/label_physics/family_labels.py data/sim_v4 data/sim_v5 \
        --out results/label_physics/family_labels.md
"""

from __future__ import annotations

import argparse
import json
from collections import Counter, defaultdict
from pathlib import Path


def family_counts(dataset: Path) -> dict[str, Counter]:
    """Family -> images, tried and positive candidates, images without a positive."""
    counts: dict[str, Counter] = defaultdict(Counter)
    for line in (dataset / "images.jsonl").read_text().splitlines():
        info = json.loads(line)
        family = counts[info["family"]]
        family["images"] += 1
        family["tried"] += info["n_tried"]
        family["positives"] += info["n_positive"]
        family["without"] += info["n_positive"] == 0
    return counts


def main(before: Path, after: Path, out: Path | None) -> None:
    a, b = family_counts(before), family_counts(after)
    assert {f: c["images"] for f, c in a.items()} == {f: c["images"] for f, c in b.items()}
    lines = [
        f"Positives per image by family: `{before.name}` → `{after.name}` (same images and "
        "candidates; images without a positive in brackets).",
        "",
        "| family | images | positives / image | without a positive |",
        "|---|---|---|---|",
    ]
    gain = {f: (b[f]["positives"] - a[f]["positives"]) / a[f]["images"] for f in a}
    for family in [*sorted(gain, key=gain.__getitem__, reverse=True), "all"]:
        ca = sum(a.values(), Counter()) if family == "all" else a[family]
        cb = sum(b.values(), Counter()) if family == "all" else b[family]
        n = ca["images"]
        lines.append(
            f"| {family} | {n} | {ca['positives'] / n:.1f} → {cb['positives'] / n:.1f} "
            f"| {ca['without']} → {cb['without']} |"
        )
    table = "\n".join(lines) + "\n"
    print(table)
    if out is not None:
        out.write_text(table)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", type=Path)
    parser.add_argument("after", type=Path)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    main(args.before, args.after, args.out)
