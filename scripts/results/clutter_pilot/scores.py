"""The top-1 score of detector checkpoints on held-out images of a simulated dataset, one-object
and clutter images apart: the median, and the share above the paper's 0.5 (the loop executes
only candidates above it). A markdown table on stdout.

    python scripts/results/clutter_pilot/scores.py data/sim_clutter/images \
        results/clutter_pilot/splits.json:splits.image_test_images LABEL=CKPT ...
"""

from __future__ import annotations

import sys

import numpy as np

from simgrasp.cli.arguments import listed_image_ids
from simgrasp.data.cornell import CornellDataset
from simgrasp.data.splits import OBJECT_SEPARATOR
from simgrasp.detectors.oriented_anchor.inference import Detector


def main(images_dir: str, listed: str, *checkpoints: str) -> None:
    dataset = CornellDataset(images_dir)
    position = {image_id: k for k, image_id in enumerate(dataset.image_ids)}
    ids = sorted(listed_image_ids(listed))
    print(f"{len(ids)} held-out images ({listed})\n")
    print("| checkpoint | images | objects | median top-1 score | top-1 above 0.5 |")
    print("|---|---|---|---|---|")
    for spec in checkpoints:
        label, path = spec.split("=", 1)
        detector = Detector.from_checkpoint(path, device="cpu")
        for kind in ("one", "clutter"):
            chosen = [
                i for i in ids
                if (OBJECT_SEPARATOR in dataset.object_ids[position[i]]) == (kind == "clutter")
            ]  # fmt: skip
            top = np.array(
                [float(detector.detect(s.rgb, s.depth_m).scores[0])
                 for s in (dataset[position[i]] for i in chosen)]
            )  # fmt: skip
            print(
                f"| {label} | {len(chosen)} | {kind} | {np.median(top):.3f} | "
                f"{(top > 0.5).sum()} / {len(top)} ({100 * (top > 0.5).mean():.0f} %) |"
            )


if __name__ == "__main__":
    main(*sys.argv[1:])
