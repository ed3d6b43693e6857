"""Rotated non-maximum suppression of grasp rectangles with exact polygon IoU.

Not OpenCV's ``cv2.dnn.NMSBoxesRotated``: it scores a rectangle lying wholly inside another
as IoU 1 (``INTERSECT_FULL``), so a small grasp inside a large one is always suppressed
whatever the threshold. Here the IoU is :func:`simgrasp.grasp.rotated_iou_pairs`, computed
only for pairs whose circumcircles overlap (other pairs have IoU 0).
"""

from __future__ import annotations

import numpy as np

from simgrasp.grasp.rectangle import rotated_iou_pairs


def rotated_nms(rects: np.ndarray, scores: np.ndarray, iou_threshold: float) -> np.ndarray:
    """Indices ``(K,)`` of the rectangles kept by greedy NMS, by descending score.

    A rectangle is suppressed when its rotated IoU with a higher-scored kept one exceeds
    ``iou_threshold``. Equal scores keep the lower index first.

    Args:
        rects: ``(N, 5)`` ``(x, y, w, h, theta_deg)``.
        scores: ``(N,)``.
    """
    rects = np.asarray(rects, dtype=np.float64).reshape(-1, 5)
    order = np.argsort(-np.asarray(scores, dtype=np.float64).reshape(-1), kind="stable")
    ranked = rects[order]
    first, second = np.triu_indices(len(ranked), k=1)  # first ranks above second
    radius = 0.5 * np.hypot(ranked[:, 2], ranked[:, 3])
    gap = np.hypot(*(ranked[first, :2] - ranked[second, :2]).T)
    close = gap < radius[first] + radius[second]
    first, second = first[close], second[close]
    overlapping = rotated_iou_pairs(ranked[first], ranked[second]) > iou_threshold
    first, second = first[overlapping], second[overlapping]
    bounds = np.searchsorted(first, np.arange(len(ranked) + 1))  # first is sorted
    suppressed = np.zeros(len(ranked), dtype=bool)
    keep = []
    for n in range(len(ranked)):
        if not suppressed[n]:
            keep.append(n)
            suppressed[second[bounds[n] : bounds[n + 1]]] = True
    return order[np.asarray(keep, dtype=np.int64)]
