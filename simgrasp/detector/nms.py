"""Rotated non-maximum suppression of grasp rectangles, by OpenCV."""

from __future__ import annotations

import cv2
import numpy as np


def rotated_nms(rects: np.ndarray, scores: np.ndarray, iou_threshold: float) -> np.ndarray:
    """Indices ``(K,)`` of the rectangles kept by greedy NMS, by descending score.

    A rectangle is suppressed when its rotated IoU with a higher-scored kept one exceeds
    ``iou_threshold``. OpenCV's ``RotatedRect`` angle turns the x axis towards +y (clockwise
    as a viewer sees the image), hence ``-theta``.

    Args:
        rects: ``(N, 5)`` ``(x, y, w, h, theta_deg)``.
        scores: ``(N,)``.
    """
    rects = np.asarray(rects, dtype=np.float64).reshape(-1, 5)
    scores = np.asarray(scores, dtype=np.float64).reshape(-1)
    if len(rects) == 0:
        return np.zeros(0, dtype=np.int64)
    boxes = [((x, y), (w, h), -t) for x, y, w, h, t in rects.tolist()]
    # OpenCV drops scores <= its (non-negative) threshold: shift them to >= 1, same order.
    shifted = (scores - scores.min() + 1.0).tolist()
    keep = cv2.dnn.NMSBoxesRotated(boxes, shifted, 0.0, float(iou_threshold))
    keep = np.asarray(keep, dtype=np.int64).reshape(-1)
    return keep[np.argsort(-scores[keep], kind="stable")]
