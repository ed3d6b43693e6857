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
    """Wrap grasp angles [deg] to ``[-90, 90)``: the only modular angle arithmetic in simgrasp.

    ``np.mod`` of a tiny negative number rounds up to the modulus itself (``mod(-1e-15, 180)``
    is 180.0), which would give 90: that case is folded back to -90.
    """
    turned = np.mod(np.asarray(angle_deg, dtype=np.float64) + 90.0, 180.0)
    wrapped = np.where(turned >= 180.0, turned - 180.0, turned) - 90.0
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


def _has_area(rects: np.ndarray) -> np.ndarray:
    """Whether rectangles ``(N, 5)`` have area: a zero width or height makes a segment or a
    point, whose intersection with anything has zero area."""
    return (rects[:, 2] != 0.0) & (rects[:, 3] != 0.0)


def _orientation(rects: np.ndarray) -> np.ndarray:
    """``+1`` where the corners p0..p3 of rectangles ``(N, 5)`` turn counter-clockwise in
    ``(x, y)`` (``w h >= 0``), ``-1`` where they turn the other way (one negative side)."""
    return np.where(rects[:, 2] * rects[:, 3] < 0.0, -1.0, 1.0)


def _clip_half_plane(
    polygon: np.ndarray, count: np.ndarray, point: np.ndarray, normal: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """One Sutherland-Hodgman step: convex polygons ``(..., K, 2)`` whose first ``count (...)``
    vertices are valid, clipped to the half-planes ``normal . (p - point) >= 0`` (``point``,
    ``normal`` ``(..., 2)``). Returns the clipped polygons ``(..., K + 2, 2)``, valid vertices
    first, and their counts.

    Each vertex keeps itself if inside, and each edge whose ends lie on opposite sides adds its
    crossing; a convex polygon crosses a line at most twice, hence ``K + 2``. A zero normal (a
    degenerate clip edge) keeps everything.
    """
    k = polygon.shape[-2]
    index = np.arange(k)
    valid = index < count[..., None]  # (..., K)
    following = np.where(index + 1 < count[..., None], index + 1, 0)
    nxt = np.take_along_axis(polygon, following[..., None], axis=-2)
    side = np.sum((polygon - point[..., None, :]) * normal[..., None, :], axis=-1)  # (..., K)
    side_next = np.take_along_axis(side, following, axis=-1)
    inside = side >= 0.0
    crosses = valid & (inside != (side_next >= 0.0))
    fraction = side / np.where(crosses, side - side_next, 1.0)  # side - side_next != 0 there
    crossing = polygon + fraction[..., None] * (nxt - polygon)
    emitted = np.stack([polygon, crossing], axis=-2).reshape(*polygon.shape[:-2], 2 * k, 2)
    emitted_valid = np.stack([valid & inside, crosses], axis=-1).reshape(*valid.shape[:-1], 2 * k)
    order = np.argsort(~emitted_valid, axis=-1, kind="stable")[..., : k + 2]
    clipped = np.take_along_axis(emitted, order[..., None], axis=-2)
    return clipped, np.minimum(emitted_valid.sum(axis=-1), k + 2)


def _polygon_area(polygon: np.ndarray, count: np.ndarray) -> np.ndarray:
    """Shoelace area ``(...)`` of polygons ``(..., K, 2)`` with ``count`` valid vertices first
    (the others are replaced by the first vertex: repeated points add no area)."""
    valid = np.arange(polygon.shape[-2]) < count[..., None]
    closed = np.where(valid[..., None], polygon, polygon[..., :1, :])
    return 0.5 * np.abs(np.sum(_cross2(closed, np.roll(closed, -1, axis=-2)), axis=-1))


def _quad_intersection_area(
    ca: np.ndarray, cb: np.ndarray, orientation_b: np.ndarray
) -> np.ndarray:
    """Intersection areas ``(...)`` of convex quads given as same-shaped corners ``(..., 4, 2)``:
    quad a clipped by the four half-planes of quad b (Sutherland-Hodgman), whose corners turn
    by ``orientation_b (...)`` (+1 counter-clockwise in ``(x, y)``, -1 clockwise).

    Exact up to rounding for every pair, degenerate ones included: a zero-width a is traversed
    forth and back (zero shoelace area); a zero-width b has two coincident, opposed edges that
    clip a down to a segment. Coordinates are taken relative to b's centre.
    """
    origin = cb.mean(axis=-2, keepdims=True)
    polygon, corners_b = ca - origin, cb - origin
    count = np.full(polygon.shape[:-2], 4)
    edges = np.roll(corners_b, -1, axis=-2) - corners_b  # (..., 4, 2)
    inward = orientation_b[..., None, None] * np.stack([-edges[..., 1], edges[..., 0]], axis=-1)
    for j in range(4):
        polygon, count = _clip_half_plane(polygon, count, corners_b[..., j, :], inward[..., j, :])
    return np.where(count >= 3, _polygon_area(polygon, count), 0.0)


def intersection_area(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Exact intersection areas ``(N, M)`` [px^2] of rotated rectangles ``a (N, 5)``, ``b (M, 5)``.

    Rectangle a is clipped by the four half-planes of rectangle b (Sutherland-Hodgman, which a
    convex clip polygon makes exact), vectorised over all pairs. A rectangle with a zero side
    (a segment or a point) intersects nothing with any area; for every other pair the result
    never exceeds the smaller rectangle beyond rounding, so no clamp is needed downstream.
    """
    a = np.asarray(a, dtype=np.float64).reshape(-1, 5)
    b = np.asarray(b, dtype=np.float64).reshape(-1, 5)
    ca = rectangle_corners(a)[:, None]  # (N, 1, 4, 2)
    cb = rectangle_corners(b)[None]  # (1, M, 4, 2)
    ca, cb = np.broadcast_arrays(ca, cb)
    orientation_b = np.broadcast_to(_orientation(b)[None, :], ca.shape[:2])
    area = _quad_intersection_area(ca, cb, orientation_b)
    return np.where(_has_area(a)[:, None] & _has_area(b)[None, :], area, 0.0)


def _jaccard(inter: np.ndarray, area_a: np.ndarray, area_b: np.ndarray) -> np.ndarray:
    """Intersection over union from the intersection and both areas (same shapes); 0 where
    the union is empty."""
    union = area_a + area_b - inter
    return np.where(union > 0, inter / np.where(union > 0, union, 1.0), 0.0)


def rotated_iou(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Jaccard index ``(N, M)`` of rotated rectangles ``a (N, 5)`` and ``b (M, 5)``, in
    ``[0, 1]``; 0 for a rectangle without area."""
    a = np.asarray(a, dtype=np.float64).reshape(-1, 5)
    b = np.asarray(b, dtype=np.float64).reshape(-1, 5)
    area_a, area_b = np.abs(a[:, 2] * a[:, 3])[:, None], np.abs(b[:, 2] * b[:, 3])[None, :]
    return _jaccard(intersection_area(a, b), area_a, area_b)


def rotated_iou_pairs(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Jaccard index ``(P,)`` of the paired rotated rectangles ``a[i]``, ``b[i]`` (both ``(P, 5)``).

    The same exact polygon clipping as :func:`rotated_iou`, for callers that have already
    chosen which pairs to compare (e.g. after a centre-distance prefilter).
    """
    a = np.asarray(a, dtype=np.float64).reshape(-1, 5)
    b = np.asarray(b, dtype=np.float64).reshape(-1, 5)
    area = _quad_intersection_area(rectangle_corners(a), rectangle_corners(b), _orientation(b))
    inter = np.where(_has_area(a) & _has_area(b), area, 0.0)
    return _jaccard(inter, np.abs(a[:, 2] * a[:, 3]), np.abs(b[:, 2] * b[:, 3]))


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
