"""Which detected rectangle the robot executes: the paper's rule (Section "Robotic Experiments").

1) candidates are all rectangles with a graspable score above 0.5; 2) the object centre is
estimated from the candidates' centres, ``x_oc = (max x + min x) / 2`` and likewise for y
(Eq. estcenter); 3) the candidate closest to that centre is executed. With no candidate above
the threshold the paper executes nothing (``no_candidate``); the ``ideal`` protocol keeps this
project's earlier fallback, the top-1 rectangle.
"""

from __future__ import annotations

import numpy as np

#: Graspable-score threshold for candidates (paper: 0.5).
CANDIDATE_SCORE = 0.5


def estimate_object_centre(centres_px: np.ndarray) -> np.ndarray:
    """Eq. estcenter: the midpoint ``(2,)`` of the min/max x and y of ``centres_px (N, 2)``."""
    centres_px = np.asarray(centres_px, dtype=np.float64).reshape(-1, 2)
    return (centres_px.max(axis=0) + centres_px.min(axis=0)) / 2.0


def centre_order(rects: np.ndarray) -> np.ndarray:
    """Indices of ``rects (N, 5)`` from the closest to the farthest from the object centre
    estimated from all their centres (Eq. estcenter); ties keep their order."""
    rects = np.asarray(rects, dtype=np.float64).reshape(-1, 5)
    centre = estimate_object_centre(rects[:, :2])
    return np.argsort(np.linalg.norm(rects[:, :2] - centre, axis=1), kind="stable")


def select_grasp(
    rects: np.ndarray,
    scores: np.ndarray,
    threshold: float = CANDIDATE_SCORE,
    top1_fallback: bool = False,
) -> int | None:
    """Index of the rectangle to execute among ``rects (N, 5)`` with ``scores (N,)``; None
    when no score exceeds ``threshold`` (or, with ``top1_fallback``, the best-scored one).

    Raises ValueError when there are no rectangles at all.
    """
    rects = np.asarray(rects, dtype=np.float64).reshape(-1, 5)
    scores = np.asarray(scores, dtype=np.float64).reshape(-1)
    if len(rects) == 0:
        raise ValueError("no grasp rectangles to select from")
    candidates = np.flatnonzero(scores > threshold)
    if len(candidates) == 0:
        return int(np.argmax(scores)) if top1_fallback else None
    return int(candidates[centre_order(rects[candidates])[0]])
