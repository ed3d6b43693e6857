"""GG-CNN's held-out tables recomputed from its committed rows with the current metric
(images without a positive label left out; sim_v3b itself was not kept, so the model cannot
be evaluated again). Writes ``eval_<split>_scored.json`` beside the rows.

Usage (from the repository root, seconds):

    python scripts/results/ggcnn/rescore_rows.py
"""

from __future__ import annotations

import json
from pathlib import Path

from simgrasp.detectors.common.evaluation import EvaluationRow, paper_tables, unscored

FOLDER = Path("results/ggcnn")


def main() -> None:
    for split in ("image", "object"):
        lines = (FOLDER / f"rows_{split}.jsonl").read_text().splitlines()
        rows = [EvaluationRow.from_dict(json.loads(line)) for line in lines]
        tables = paper_tables(rows)
        result = {"tables": tables, "images": len(rows), "unscored_images": unscored(rows)}
        (FOLDER / f"eval_{split}_scored.json").write_text(json.dumps(result, indent=2) + "\n")
        print(
            f"{split}-wise: {100 * tables['jaccard']['0.25']:.1f} % at Jaccard 0.25 over "
            f"{len(rows) - result['unscored_images']} of {len(rows)} images"
        )


if __name__ == "__main__":
    main()
