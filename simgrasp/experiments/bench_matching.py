"""The paper's Table I: Angle Matching vs Jaccard Matching on a dataset's training batches.

For each anchor setting (k, feature) and matcher, over the same augmented batches: the mean
angle difference [deg] between positive anchors and their ground truths, in two
conventions, the mean rotated IoU, the positives per image, the median time [ms] one
batch's matching takes (the paper's t_match) and the median time [s] of a whole training
iteration with that matcher: matching, forward, loss, backward and the SGD step (t_iter).

The two angle conventions: *wrapped* is the grasp-angle difference modulo 180°, in
[0°, 90°] (a rectangle at 89° and one at -89° differ by 2°); *as stored* is the plain
|θ_gt - θ_anchor| of angles kept in [-90°, 90°), in [0°, 180°). Jaccard Matching's square
anchors at θ and θ + 90° are the same box, so it matches a ground truth to either, and the
two conventions part there; the paper's 60° mean for JM is what the second one gives.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import torch

from simgrasp.data.augment import AugmentConfig
from simgrasp.data.cornell import CornellDataset
from simgrasp.detectors.common.training_data import TrainingBatch, TrainingImages
from simgrasp.detectors.oriented_anchor.config import DetectorConfig
from simgrasp.detectors.oriented_anchor.matching import MATCHERS, Matcher
from simgrasp.detectors.oriented_anchor.model import GraspNet
from simgrasp.detectors.oriented_anchor.training import TrainConfig, train_step
from simgrasp.grasp.rectangle import angle_difference_deg, rotated_iou_pairs


@dataclass(frozen=True)
class MatchingStats:
    """One line of Table I for one matcher."""

    matcher: str
    k: int
    feature: str
    mean_angle_difference_deg: float
    mean_angle_difference_as_stored_deg: float
    mean_iou: float
    positives_per_image: float
    match_ms: float
    iteration_s: float


def matching_table(
    dataset: CornellDataset,
    ks: Sequence[int] = (4, 6, 8),
    features: Sequence[str] = ("c4", "c5"),
    batch_size: int = 16,
    num_batches: int = 10,
    seed: int = 0,
    iteration_batches: int = 3,
    backbone: str = "mobilenet_v3_small",
) -> list[MatchingStats]:
    """Table I rows for every ``k`` x ``feature`` x matcher, on ``num_batches`` batches;
    t_iter is the median of ``iteration_batches`` training iterations of a ``backbone``
    detector (after one not counted), each matcher from the same initial weights."""
    rng = np.random.default_rng(seed)
    images = TrainingImages(dataset, range(len(dataset)), "rgb", 320, AugmentConfig())
    batches = [
        images.batch(rng.integers(0, len(images), batch_size), rng) for _ in range(num_batches)
    ]
    table = []
    for k in ks:
        for feature in features:
            config = DetectorConfig(backbone=backbone, feature=feature, k=k, input_mode="rgb")
            grid = config.anchor_grid((320, 320))
            anchors = grid.rects()
            for name, matcher in MATCHERS.items():
                times: list[float] = []
                wrapped: list[np.ndarray] = []
                as_stored: list[np.ndarray] = []
                ious: list[np.ndarray] = []
                positives = 0
                for batch in batches:
                    gt_rects = batch.gt_rects
                    tic = time.perf_counter()
                    match = matcher(grid, gt_rects, batch.gt_image, batch_size)
                    times.append(1e3 * (time.perf_counter() - tic))
                    _, anchor = np.nonzero(match.positive)
                    gt = gt_rects[match.gt_index[match.positive]]
                    wrapped.append(angle_difference_deg(gt[:, 4], anchors[anchor, 4]))
                    as_stored.append(np.abs(gt[:, 4] - anchors[anchor, 4]))
                    ious.append(rotated_iou_pairs(gt, anchors[anchor]))
                    positives += len(anchor)
                table.append(
                    MatchingStats(
                        name,
                        k,
                        feature,
                        _mean(wrapped),
                        _mean(as_stored),
                        _mean(ious),
                        positives / (batch_size * num_batches),
                        float(np.median(times)),
                        _iteration_s(config, matcher, batches, iteration_batches, seed),
                    )
                )
    return table


def _mean(parts: list[np.ndarray]) -> float:
    values = np.concatenate(parts)
    return float(values.mean()) if len(values) else float("nan")


def _iteration_s(
    config: DetectorConfig,
    matcher: Matcher,
    batches: Sequence[TrainingBatch],
    iterations: int,
    seed: int,
) -> float:
    """Median wall time [s] of ``iterations`` training steps with ``matcher`` (one more,
    first, is not counted: it allocates)."""
    torch.manual_seed(seed)
    model = GraspNet(config)
    train_config = TrainConfig()
    optimizer = torch.optim.SGD(model.parameters(), lr=1e-3, momentum=train_config.momentum)
    grid, coder = config.anchor_grid((320, 320)), config.coder()
    times = []
    for i in range(iterations + 1):
        tic = time.perf_counter()
        train_step(model, optimizer, batches[i % len(batches)], matcher, grid, coder, train_config)
        if i > 0:
            times.append(time.perf_counter() - tic)
    return float(np.median(times))


def format_matching_table(table: Sequence[MatchingStats]) -> str:
    """Table I as text: one line per (k, feature), ``JM / AM`` side by side as in the paper
    (dAng wrapped, then as stored: see the module docstring)."""
    by_key = {(s.k, s.feature, s.matcher): s for s in table}
    columns = (
        ("dAng wrapped", lambda s: f"{s.mean_angle_difference_deg:.0f}"),
        ("dAng as stored", lambda s: f"{s.mean_angle_difference_as_stored_deg:.0f}"),
        ("IoU", lambda s: f"{s.mean_iou:.2f}"),
        ("pos/img", lambda s: f"{s.positives_per_image:.1f}"),
        ("t_match ms", lambda s: f"{s.match_ms:.2f}"),
        ("t_iter s", lambda s: f"{s.iteration_s:.2f}"),
    )
    header = f"{'anchors':>8} {'feat':>5} " + " ".join(
        f"{f'{title} (JM/AM)':>22}" for title, _ in columns
    )
    lines = [header]
    for k, feature in dict.fromkeys((s.k, s.feature) for s in table):
        jm, am = by_key[(k, feature, "jaccard")], by_key[(k, feature, "angle")]
        cells = " ".join(f"{f'{cell(jm)} / {cell(am)}':>22}" for _, cell in columns)
        lines.append(f"{f'k={k}':>8} {feature:>5} {cells}")
    return "\n".join(lines)
