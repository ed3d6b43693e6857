"""The paper's Table I: Angle Matching vs Jaccard Matching on a dataset's training batches.

For each anchor setting (k, feature) and matcher, over the same augmented batches: the mean
angle difference [deg] and mean rotated IoU between positive anchors and their ground
truths, the positives per image, and the median time [ms] one batch's matching takes.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from simgrasp.data.augment import AugmentConfig
from simgrasp.data.cornell import CornellDataset
from simgrasp.detector.config import DetectorConfig
from simgrasp.detector.matching import MATCHERS
from simgrasp.detector.training_data import TrainingImages
from simgrasp.grasp.rectangle import angle_difference_deg, rotated_iou_pairs


@dataclass(frozen=True)
class MatchingStats:
    """One line of Table I for one matcher."""

    matcher: str
    k: int
    feature: str
    mean_angle_difference_deg: float
    mean_iou: float
    positives_per_image: float
    match_ms: float


def matching_table(
    dataset: CornellDataset,
    ks: Sequence[int] = (4, 6, 8),
    features: Sequence[str] = ("c4", "c5"),
    batch_size: int = 16,
    num_batches: int = 10,
    seed: int = 0,
) -> list[MatchingStats]:
    """Table I rows for every ``k`` x ``feature`` x matcher, on ``num_batches`` batches."""
    rng = np.random.default_rng(seed)
    images = TrainingImages(dataset, range(len(dataset)), "rgb", 320, AugmentConfig())
    batches = [
        images.batch(rng.integers(0, len(images), batch_size), rng)[1:] for _ in range(num_batches)
    ]
    table = []
    for k in ks:
        for feature in features:
            grid = DetectorConfig(feature=feature, k=k).anchor_grid((320, 320))
            anchors = grid.rects()
            for name, matcher in MATCHERS.items():
                times: list[float] = []
                angles: list[np.ndarray] = []
                ious: list[np.ndarray] = []
                positives = 0
                for gt_rects, gt_image in batches:
                    tic = time.perf_counter()
                    match = matcher(grid, gt_rects, gt_image, batch_size)
                    times.append(1e3 * (time.perf_counter() - tic))
                    _, anchor = np.nonzero(match.positive)
                    gt = gt_rects[match.gt_index[match.positive]]
                    angles.append(angle_difference_deg(gt[:, 4], anchors[anchor, 4]))
                    ious.append(rotated_iou_pairs(gt, anchors[anchor]))
                    positives += len(anchor)
                all_angles, all_ious = np.concatenate(angles), np.concatenate(ious)
                table.append(
                    MatchingStats(
                        name,
                        k,
                        feature,
                        float(all_angles.mean()) if len(all_angles) else float("nan"),
                        float(all_ious.mean()) if len(all_ious) else float("nan"),
                        positives / (batch_size * num_batches),
                        float(np.median(times)),
                    )
                )
    return table


def format_matching_table(table: Sequence[MatchingStats]) -> str:
    """Table I as text: one line per (k, feature), ``JM / AM`` side by side as in the paper."""
    by_key = {(s.k, s.feature, s.matcher): s for s in table}
    lines = [
        f"{'anchors':>8} {'feat':>5} {'mean dAng (JM/AM)':>19} {'mean IoU (JM/AM)':>18} "
        f"{'pos/img (JM/AM)':>17} {'t_match ms (JM/AM)':>20}"
    ]
    for k, feature in dict.fromkeys((s.k, s.feature) for s in table):
        jm, am = by_key[(k, feature, "jaccard")], by_key[(k, feature, "angle")]
        lines.append(
            f"{f'k={k}':>8} {feature:>5} "
            f"{f'{jm.mean_angle_difference_deg:.0f} / {am.mean_angle_difference_deg:.0f}':>19} "
            f"{f'{jm.mean_iou:.2f} / {am.mean_iou:.2f}':>18} "
            f"{f'{jm.positives_per_image:.1f} / {am.positives_per_image:.1f}':>17} "
            f"{f'{jm.match_ms:.2f} / {am.match_ms:.2f}':>20}"
        )
    return "\n".join(lines)
