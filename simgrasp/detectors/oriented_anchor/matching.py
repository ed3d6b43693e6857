"""Which anchors are positive for which ground truth: Angle Matching and Jaccard Matching.

Both matchers take a whole batch at once: the ground truths of all images concatenated,
``gt_rects (G, 5)`` with ``gt_image (G,)`` saying which image each belongs to, and return a
:class:`Match` with ``gt_index (B, A)``: for every image and anchor, the index into
``gt_rects`` of the ground truth it regresses to, or -1 for a negative. No Python loop runs
over anchors or ground truths.

Angle Matching (paper, Section III.C): anchor ``a`` is positive for a ground truth when the
GT centre lies in the anchor's cell (see :mod:`simgrasp.detectors.oriented_anchor.anchors`) and
``|wrap(theta_gt - theta_a)| < 90/k``. Tie rule: an angle exactly halfway between two anchors
(``|diff| == 90/k``) goes to the anchor with the larger angle, so every ground truth inside
the grid has exactly one anchor. When several ground truths fall on one anchor, the anchor
takes the one with the smallest angle difference, then the smallest centre distance, then
the lowest index.

Jaccard Matching (the classic alternative, for the paper's Table I): an anchor is positive
when its rotated IoU with some ground truth is >= 0.5 and takes the GT of highest IoU (ties:
lowest index). Pairs that cannot reach the threshold are discarded before the exact IoU:
first cells farther from the GT than the two circumradii, then pairs whose axis-aligned
bounding boxes overlap less than ``t (area_gt + area_a) / (1 + t)``, the least intersection
IoU >= t needs, or whose areas differ by more than a factor 1/t (IoU <= min/max area).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from simgrasp.detectors.oriented_anchor.anchors import AnchorGrid, angle_bin
from simgrasp.grasp.rectangle import angle_difference_deg, rotated_iou_pairs
from simgrasp.registry import Registry

#: IoU an anchor needs with a ground truth to be positive under Jaccard Matching.
JACCARD_THRESHOLD = 0.5


@dataclass(frozen=True)
class Match:
    """Anchor assignment for a batch.

    Attributes:
        gt_index: ``(B, A) int64``; index into the batch's ``gt_rects`` or -1 (negative).
    """

    gt_index: np.ndarray

    @property
    def positive(self) -> np.ndarray:
        """``(B, A) bool``: anchors matched to a ground truth."""
        return self.gt_index >= 0


def _assign(
    num_images: int,
    num_anchors: int,
    image: np.ndarray,
    anchor: np.ndarray,
    gt: np.ndarray,
    keys: tuple[np.ndarray, ...],
) -> Match:
    """Give each (image, anchor) of the candidate pairs the GT that sorts first by ``keys``."""
    gt_index = np.full(num_images * num_anchors, -1, dtype=np.int64)
    flat = image * num_anchors + anchor
    order = np.lexsort(tuple(reversed((flat, *keys, gt))))  # lexsort's primary key is last
    first = np.unique(flat[order], return_index=True)[1]
    gt_index[flat[order][first]] = gt[order][first]
    return Match(gt_index.reshape(num_images, num_anchors))


def angle_matching(
    grid: AnchorGrid, gt_rects: np.ndarray, gt_image: np.ndarray, num_images: int
) -> Match:
    """Angle Matching of a batch (see the module docstring)."""
    gt_rects = np.asarray(gt_rects, dtype=np.float64).reshape(-1, 5)
    gt_image = np.asarray(gt_image, dtype=np.int64).reshape(-1)
    cell = grid.cell_index(gt_rects[:, :2])
    keep = np.flatnonzero(cell >= 0)
    anchor = cell[keep] * grid.k + angle_bin(gt_rects[keep, 4], grid.k)
    anchors = grid.rects()[anchor]
    dtheta = angle_difference_deg(gt_rects[keep, 4], anchors[:, 4])
    distance = np.hypot(*(gt_rects[keep, :2] - anchors[:, :2]).T)
    return _assign(num_images, grid.num_anchors, gt_image[keep], anchor, keep, (dtheta, distance))


def jaccard_matching(
    grid: AnchorGrid,
    gt_rects: np.ndarray,
    gt_image: np.ndarray,
    num_images: int,
    threshold: float = JACCARD_THRESHOLD,
) -> Match:
    """Jaccard Matching of a batch (see the module docstring)."""
    gt_rects = np.asarray(gt_rects, dtype=np.float64).reshape(-1, 5)
    gt_image = np.asarray(gt_image, dtype=np.int64).reshape(-1)
    anchors = grid.rects()  # (A, 5)
    # Cells whose anchors' circumcircle meets the GT's: the only ones with any overlap.
    reach = 0.5 * np.hypot(gt_rects[:, 2], gt_rects[:, 3]) + grid.size_px / np.sqrt(2.0)  # (G,)
    offset = gt_rects[:, None, :2] - grid.cell_centres()[None]  # (G, C, 2)
    gt, cell = np.nonzero(np.einsum("gcx,gcx->gc", offset, offset) < (reach**2)[:, None])
    gt = np.repeat(gt, grid.k)
    anchor = (cell[:, None] * grid.k + np.arange(grid.k)).ravel()
    # IoU >= t needs intersection >= t (area_gt + area_a) / (1 + t); the intersection lies
    # inside the intersection of the axis-aligned bounding boxes, whose area bounds it.
    a, b = gt_rects[gt], anchors[anchor]  # (P, 5) pairs
    half_a, half_b = _half_extents(a), _half_extents(b)
    overlap = np.clip(half_a + half_b - np.abs(a[:, :2] - b[:, :2]), 0.0, None)
    overlap = np.minimum(overlap, 2 * np.minimum(half_a, half_b))
    area_a, area_b = a[:, 2] * a[:, 3], b[:, 2] * b[:, 3]
    needed = threshold * (area_a + area_b) / (1.0 + threshold)
    candidate = (overlap[:, 0] * overlap[:, 1] >= needed) & (  # and IoU <= min/max area
        np.minimum(area_a, area_b) >= threshold * np.maximum(area_a, area_b)
    )
    gt, anchor = gt[candidate], anchor[candidate]
    iou = rotated_iou_pairs(a[candidate], b[candidate])
    ok = iou >= threshold
    gt, anchor, iou = gt[ok], anchor[ok], iou[ok]
    return _assign(num_images, grid.num_anchors, gt_image[gt], anchor, gt, (-iou,))


def _half_extents(rects: np.ndarray) -> np.ndarray:
    """Half sizes ``(N, 2)`` (x, y) of the axis-aligned bounding boxes of ``rects (N, 5)``."""
    c, s = np.abs(np.cos(np.deg2rad(rects[:, 4]))), np.abs(np.sin(np.deg2rad(rects[:, 4])))
    return 0.5 * np.column_stack(
        [rects[:, 2] * c + rects[:, 3] * s, rects[:, 2] * s + rects[:, 3] * c]
    )


#: A matcher: ``(grid, gt_rects (G, 5), gt_image (G,), num_images) -> Match``.
Matcher = Callable[[AnchorGrid, np.ndarray, np.ndarray, int], Match]

#: The registry the training loop, the benchmark and the CLI draw their choices from.
MATCHERS: Registry[Matcher] = Registry("matching", "matchings")
MATCHERS.register("angle", angle_matching)
MATCHERS.register("jaccard", jaccard_matching)
