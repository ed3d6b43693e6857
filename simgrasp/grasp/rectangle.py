"""The grasp rectangle: one convention for the detector, the oracle, evaluation and the loop.

A grasp is a rotated rectangle ``(x, y, w, h, theta)`` in **image pixels**, stored as an
array row ``(N, 5)`` or as a :class:`GraspRectangle`:

- ``(x, y)``: centre; image x points right, image y points **down**.
- ``w``: the **jaw opening**, the length of the first edge of a Cornell rectangle (p0 -> p1).
- ``h``: the jaw (finger plate) size, the length of the second edge (p1 -> p2).
- ``theta``: degrees, the angle of the p0 -> p1 edge measured counter-clockwise *as a viewer
  sees the image*. Because image y points down, ``theta = -atan2(y1 - y0, x1 - x0)``.
  A parallel-jaw grasp repeats every 180 degrees, so ``theta`` lives in ``[-90, 90)``;
  :func:`wrap_angle_deg` is the one place that does this modular arithmetic.

In image coordinates the jaw axis (the w edge) points along ``u = (cos t, -sin t)`` and the
plate axis (the h edge) along ``v = (sin t, cos t)``. Corners are ordered like Cornell's:
``p0 = c - u w/2 - v h/2``, ``p1 = c + u w/2 - v h/2``, ``p2 = c + u w/2 + v h/2``,
``p3 = c - u w/2 + v h/2``.

Invariant: ``rectangles_from_corners(rectangle_corners(r)) == r`` up to the 180 degree
symmetry of ``theta`` (tested as a round trip).

The rectangle metric of the paper (Section IV.C): a prediction is correct if, for some
ground truth, the angle difference (modulo 180 degrees) is below 30 degrees and the Jaccard
index (exact polygon intersection over union) exceeds 0.25.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Default thresholds of the rectangle metric (paper, Section IV.C).
METRIC_ANGLE_DEG = 30.0
METRIC_JACCARD = 0.25


def wrap_angle_deg(angle_deg: np.ndarray | float) -> np.ndarray | float:
    """Wrap grasp angles [deg] to ``[-90, 90)``: the only modular angle arithmetic in simgrasp."""
    wrapped = np.mod(np.asarray(angle_deg, dtype=np.float64) + 90.0, 180.0) - 90.0
    return float(wrapped) if np.ndim(wrapped) == 0 else wrapped


def angle_difference_deg(a_deg: np.ndarray | float, b_deg: np.ndarray | float) -> np.ndarray:
    """Absolute difference of grasp angles [deg] modulo 180, in ``[0, 90]``.

    ``angle_difference_deg(179, -179) == 2``. Broadcasts like numpy.
    """
    return np.abs(wrap_angle_deg(np.subtract(a_deg, b_deg)))


@dataclass(frozen=True)
class GraspRectangle:
    """One grasp rectangle in image pixels and degrees (see the module docstring)."""

    x: float
    y: float
    w: float
    h: float
    theta_deg: float

    def to_array(self) -> np.ndarray:
        """``(5,)`` array ``(x, y, w, h, theta_deg)``."""
        return np.array([self.x, self.y, self.w, self.h, self.theta_deg], dtype=np.float64)

    @classmethod
    def from_array(cls, row: np.ndarray) -> GraspRectangle:
        """Build from a ``(5,)`` row; theta is wrapped to ``[-90, 90)``."""
        x, y, w, h, theta = (float(v) for v in np.asarray(row, dtype=np.float64).reshape(5))
        return cls(x, y, w, h, float(wrap_angle_deg(theta)))

    def corners(self) -> np.ndarray:
        """``(4, 2)`` corners p0..p3 in image pixels."""
        return rectangle_corners(self.to_array()[None])[0]

    def as_dict(self) -> dict[str, float]:
        return {"x": self.x, "y": self.y, "w": self.w, "h": self.h, "theta_deg": self.theta_deg}


def jaw_axis(theta_deg: np.ndarray | float) -> np.ndarray:
    """Unit vector(s) ``(..., 2)`` along the jaw opening (w edge) in image coordinates."""
    t = np.deg2rad(np.asarray(theta_deg, dtype=np.float64))
    return np.stack([np.cos(t), -np.sin(t)], axis=-1)


def rectangle_corners(rects: np.ndarray) -> np.ndarray:
    """Corners ``(N, 4, 2)`` of rectangles ``(N, 5)``, ordered p0, p1, p2, p3."""
    rects = np.asarray(rects, dtype=np.float64).reshape(-1, 5)
    centre = rects[:, None, :2]  # (N, 1, 2)
    u = jaw_axis(rects[:, 4])[:, None, :] * (rects[:, 2, None, None] / 2.0)
    t = np.deg2rad(rects[:, 4])
    v = np.stack([np.sin(t), np.cos(t)], axis=-1)[:, None, :] * (rects[:, 3, None, None] / 2.0)
    signs_u = np.array([-1.0, 1.0, 1.0, -1.0])[None, :, None]
    signs_v = np.array([-1.0, -1.0, 1.0, 1.0])[None, :, None]
    return centre + signs_u * u + signs_v * v


def grasp_corners_3d(
    centre: np.ndarray,
    jaw: np.ndarray,
    plate: np.ndarray,
    width_m: np.ndarray | float,
    plate_m: float,
) -> np.ndarray:
    """Corners ``(N, 4, 3)`` [m] of 3D grasp rectangles, ordered like p0..p3: ``centre``,
    unit ``jaw`` and ``plate`` axes ``(N, 3)``, jaw opening ``width_m (N,)`` (or one float
    for all), plate size.

    Projected into an image and passed to :func:`rectangles_from_corners`, they give the
    grasp's image rectangle (w along the jaw, h along the plate).
    """
    centre, jaw, plate = (
        np.asarray(a, dtype=np.float64).reshape(-1, 3) for a in (centre, jaw, plate)
    )
    half_w = np.asarray(width_m, dtype=np.float64).reshape(-1, 1) / 2.0
    half_h = plate_m / 2.0
    return np.stack(
        [
            centre - jaw * half_w - plate * half_h,
            centre + jaw * half_w - plate * half_h,
            centre + jaw * half_w + plate * half_h,
            centre - jaw * half_w + plate * half_h,
        ],
        axis=1,
    )


def rectangles_from_corners(corners: np.ndarray) -> np.ndarray:
    """Rectangles ``(N, 5)`` from corners ``(N, 4, 2)`` ordered like Cornell's p0..p3.

    ``w = |p1 - p0|``, ``h = |p2 - p1|``, centre = mean of the corners,
    ``theta = -atan2(y1 - y0, x1 - x0)`` wrapped to ``[-90, 90)``.
    """
    corners = np.asarray(corners, dtype=np.float64).reshape(-1, 4, 2)
    edge_w = corners[:, 1] - corners[:, 0]
    edge_h = corners[:, 2] - corners[:, 1]
    theta = wrap_angle_deg(-np.degrees(np.arctan2(edge_w[:, 1], edge_w[:, 0])))
    return np.column_stack(
        [
            corners.mean(axis=1),
            np.linalg.norm(edge_w, axis=1),
            np.linalg.norm(edge_h, axis=1),
            np.atleast_1d(theta),
        ]
    )


def _cross2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _inside(points: np.ndarray, quads: np.ndarray, eps: float) -> np.ndarray:
    """Whether ``points (..., P, 2)`` lie in convex ``quads (..., 4, 2)`` (boundary included)."""
    edges = np.roll(quads, -1, axis=-2) - quads  # (..., 4, 2)
    rel = points[..., :, None, :] - quads[..., None, :, :]  # (..., P, 4, 2)
    side = _cross2(edges[..., None, :, :], rel)  # (..., P, 4)
    orientation = np.sign(_cross2(edges[..., 0, :], edges[..., 1, :]))[..., None, None]
    return np.all(side * orientation >= -eps, axis=-1)


def _polygon_area(points: np.ndarray) -> np.ndarray:
    """Shoelace area of closed polygons ``(..., P, 2)``."""
    return 0.5 * np.abs(np.sum(_cross2(points, np.roll(points, -1, axis=-2)), axis=-1))


def intersection_area(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Exact intersection areas ``(N, M)`` [px^2] of rotated rectangles ``a (N, 5)``, ``b (M, 5)``.

    The intersection of two convex quadrilaterals is the convex hull of the corners of each
    inside the other plus the pairwise edge crossings; those points are sorted by angle about
    their mean and summed with the shoelace formula. Vectorised over all pairs.
    """
    ca = rectangle_corners(a)[:, None]  # (N, 1, 4, 2)
    cb = rectangle_corners(b)[None]  # (1, M, 4, 2)
    return _quad_intersection_area(*np.broadcast_arrays(ca, cb))


def _quad_intersection_area(ca: np.ndarray, cb: np.ndarray) -> np.ndarray:
    """Intersection areas ``(...)`` of convex quads given as same-shaped corners ``(..., 4, 2)``."""
    batch_shape = ca.shape[:-2]
    scale = max(1.0, float(np.abs(np.concatenate([ca.ravel(), cb.ravel()])).max(initial=1.0)))
    eps = 1e-9 * scale * scale

    a_in_b = _inside(ca, cb, eps)  # (..., 4)
    b_in_a = _inside(cb, ca, eps)

    # Edge crossings: edge i of a (p + s r) with edge j of b (q + t e), s, t in [0, 1].
    p = ca[..., :, None, :]
    r = (np.roll(ca, -1, axis=-2) - ca)[..., :, None, :]
    q = cb[..., None, :, :]
    e = (np.roll(cb, -1, axis=-2) - cb)[..., None, :, :]
    denom = _cross2(r, e)  # (..., 4, 4)
    parallel = np.abs(denom) < eps
    safe = np.where(parallel, 1.0, denom)
    s = _cross2(q - p, e) / safe
    t = _cross2(q - p, r) / safe
    crossing = (~parallel) & (s >= 0) & (s <= 1) & (t >= 0) & (t <= 1)
    cross_pts = (p + s[..., None] * r).reshape(*batch_shape, 16, 2)

    points = np.concatenate([ca, cb, cross_pts], axis=-2)  # (..., 24, 2)
    valid = np.concatenate([a_in_b, b_in_a, crossing.reshape(*batch_shape, 16)], axis=-1)
    count = valid.sum(axis=-1)
    centre = np.sum(points * valid[..., None], axis=-2) / np.maximum(count, 1)[..., None]
    rel = points - centre[..., None, :]
    angle = np.where(valid, np.arctan2(rel[..., 1], rel[..., 0]), np.inf)
    order = np.argsort(angle, axis=-1)
    ordered = np.take_along_axis(points, order[..., None], axis=-2)
    ordered_valid = np.take_along_axis(valid, order, axis=-1)
    # Pad with the first valid point: repeated points add zero area and close the loop.
    ordered = np.where(ordered_valid[..., None], ordered, ordered[..., :1, :])
    area = _polygon_area(ordered)
    return np.where(count >= 3, area, 0.0)


def rotated_iou(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Jaccard index ``(N, M)`` of rotated rectangles ``a (N, 5)`` and ``b (M, 5)``."""
    a = np.asarray(a, dtype=np.float64).reshape(-1, 5)
    b = np.asarray(b, dtype=np.float64).reshape(-1, 5)
    area_a, area_b = np.abs(a[:, 2] * a[:, 3])[:, None], np.abs(b[:, 2] * b[:, 3])[None, :]
    # No intersection exceeds the smaller rectangle: the clamp keeps a degenerate (zero-width)
    # rectangle, whose corners coincide and fool the hull, at Jaccard 0 instead of above 1.
    inter = np.minimum(intersection_area(a, b), np.minimum(area_a, area_b))
    union = area_a + area_b - inter
    return np.where(union > 0, inter / np.maximum(union, 1e-12), 0.0)


def rotated_iou_pairs(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Jaccard index ``(P,)`` of the paired rotated rectangles ``a[i]``, ``b[i]`` (both ``(P, 5)``).

    The same exact polygon clipping as :func:`rotated_iou`, for callers that have already
    chosen which pairs to compare (e.g. after a centre-distance prefilter).
    """
    a = np.asarray(a, dtype=np.float64).reshape(-1, 5)
    b = np.asarray(b, dtype=np.float64).reshape(-1, 5)
    inter = _quad_intersection_area(rectangle_corners(a), rectangle_corners(b))
    union = a[:, 2] * a[:, 3] + b[:, 2] * b[:, 3] - inter
    return np.where(union > 0, inter / np.maximum(union, 1e-12), 0.0)


def rectangle_metric(
    prediction: np.ndarray,
    ground_truth: np.ndarray,
    angle_threshold_deg: float = METRIC_ANGLE_DEG,
    jaccard_threshold: float = METRIC_JACCARD,
) -> bool:
    """The paper's rectangle metric for one predicted rectangle ``(5,)`` against GT ``(M, 5)``.

    True if some ground truth has angle difference < ``angle_threshold_deg`` and
    Jaccard index > ``jaccard_threshold``. False when there is no ground truth.
    """
    ground_truth = np.asarray(ground_truth, dtype=np.float64).reshape(-1, 5)
    if len(ground_truth) == 0:
        return False
    prediction = np.asarray(prediction, dtype=np.float64).reshape(1, 5)
    close_angle = angle_difference_deg(prediction[0, 4], ground_truth[:, 4]) < angle_threshold_deg
    if not close_angle.any():
        return False
    iou = rotated_iou(prediction, ground_truth[close_angle])[0]
    return bool(np.any(iou > jaccard_threshold))


@dataclass(frozen=True)
class Detections:
    """Grasp rectangles with graspable scores, as a policy or the detector returns them.

    Attributes:
        rects: ``(N, 5)`` rectangles in image pixels / degrees, sorted by descending score.
        scores: ``(N,)`` graspable scores in ``[0, 1]``.
    """

    rects: np.ndarray
    scores: np.ndarray

    def __post_init__(self) -> None:
        rects = np.asarray(self.rects, dtype=np.float64).reshape(-1, 5)
        scores = np.asarray(self.scores, dtype=np.float64).reshape(-1)
        if len(rects) != len(scores):
            raise ValueError(f"{len(rects)} rectangles but {len(scores)} scores")
        order = np.argsort(-scores, kind="stable")
        object.__setattr__(self, "rects", rects[order])
        object.__setattr__(self, "scores", scores[order])

    @classmethod
    def empty(cls) -> Detections:
        """No grasp at all (a policy that found nothing)."""
        return cls(np.zeros((0, 5)), np.zeros(0))

    def __len__(self) -> int:
        return len(self.scores)

    def __getitem__(self, index: int | slice | np.ndarray) -> Detections:
        """The detections at ``index``: an int, a slice, an index array or a boolean mask
        ``(N,)``; always a :class:`Detections` (re-sorted by score)."""
        if isinstance(index, (int, np.integer)):
            index = slice(int(index), int(index) + 1 if int(index) != -1 else None)
        return Detections(self.rects[index], self.scores[index])

    def above(self, score: float) -> Detections:
        """The detections scoring strictly more than ``score``."""
        return self[self.scores > score]

    def top(self, k: int) -> Detections:
        """The ``k`` best-scoring detections (fewer if there are fewer)."""
        return self[:k]
