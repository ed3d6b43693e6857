"""GG-CNN's training targets: grasp rectangles -> the four per-pixel maps.

For each ground-truth rectangle ``(x, y, w, h, θ)`` (:mod:`simgrasp.grasp.rectangle`), its
*centre third* — the rectangle shrunk to ``w / 3`` along the jaw axis, its full ``h`` along
the plate axis, as GG-CNN's ``compact_polygon_coords`` draws it — is filled with

- Q = 1,
- ``cos 2θ`` and ``sin 2θ`` (θ in radians, this project's convention: counter-clockwise as
  a viewer sees the image, so the encoding is unchanged by the 180 degree symmetry),
- W = ``min(w, width_scale_px) / width_scale_px`` (the full opening, clipped like GG-CNN's),

and every other pixel is 0 in all four maps. Pixel ``(i, j)`` has its centre at image
coordinates ``(x=j, y=i)`` (as in
:func:`simgrasp.detectors.common.input.centre_crop`) and belongs to
a centre third when that centre lies inside it or on its boundary. Overlapping rectangles:
**the later one in the list wins** (it overwrites the angle and width; Q is 1 either way),
as GG-CNN's drawing loop does.

With ``--unlabelled ignored`` (:func:`supervised_pixels`) the loss counts only the pixels an
image says something about: those off every object (table, or an augmented crop's zero
border: Q = 0 is right there) and those in a label's centre third, graspable (Q = 1) or
verified ungraspable (``cneg``: Q = 0 unless a graspable one covers it too). A clutter image
labels about 20 candidates over 2 to 6 objects, so its other object pixels carry no label,
and Q = 0 there would teach that good grasps are bad.

Invariant (tested as a round trip with :func:`simgrasp.detectors.ggcnn.inference.grasps_from_maps`):
the maps of rectangles more than the peak distance apart, with ``h = w / 2`` and centre
thirds under 16 px across (twice the Q blur's 8 px radius: a wider flat top has no single
maximum), decode back to those rectangles within a pixel and a degree.
"""

from __future__ import annotations

import numpy as np

from simgrasp.grasp.rectangle import jaw_axis, rectangle_corners

#: Fraction of the jaw opening that the centre third keeps.
CENTRE_FRACTION = 1.0 / 3.0
#: Slack [px] on the centre third's boundary, for pixel centres on it up to rounding.
_BOUNDARY_PX = 1e-9


def centre_third(rects: np.ndarray) -> np.ndarray:
    """The centre thirds ``(N, 5)`` of rectangles ``(N, 5)``: ``w / 3``, the rest unchanged."""
    thirds = np.array(rects, dtype=np.float64).reshape(-1, 5)
    thirds[:, 2] *= CENTRE_FRACTION
    return thirds


def rectangle_pixels(rect: np.ndarray, shape_hw: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """``(rows, cols)`` of the pixels whose centres lie in rectangle ``(5,)`` (boundary in)."""
    rect = np.asarray(rect, dtype=np.float64).reshape(5)
    corners = rectangle_corners(rect[None])[0]  # (4, 2)
    lo = np.maximum(np.floor(corners.min(axis=0)), 0).astype(int)
    hi = np.minimum(np.ceil(corners.max(axis=0)), np.array(shape_hw[::-1]) - 1).astype(int)
    if np.any(hi < lo):
        return np.zeros(0, dtype=int), np.zeros(0, dtype=int)
    cols, rows = np.meshgrid(np.arange(lo[0], hi[0] + 1), np.arange(lo[1], hi[1] + 1))
    offset = np.stack([cols - rect[0], rows - rect[1]], axis=-1)  # (h, w, 2) from the centre
    u = jaw_axis(rect[4])  # along w
    v = np.array([-u[1], u[0]])  # along h: (sin t, cos t), as in the rectangle module
    inside = (np.abs(offset @ u) <= rect[2] / 2 + _BOUNDARY_PX) & (
        np.abs(offset @ v) <= rect[3] / 2 + _BOUNDARY_PX
    )
    return rows[inside], cols[inside]


def grasp_maps(rects: np.ndarray, shape_hw: tuple[int, int], width_scale_px: float) -> np.ndarray:
    """The target maps ``(4, H, W) float32`` (Q, cos 2θ, sin 2θ, W) of rectangles ``(N, 5)``."""
    maps = np.zeros((4, *shape_hw), dtype=np.float32)
    for rect, third in zip(np.reshape(rects, (-1, 5)), centre_third(rects), strict=True):
        rows, cols = rectangle_pixels(third, shape_hw)
        two_theta = 2.0 * np.deg2rad(rect[4])
        width = min(rect[2], width_scale_px) / width_scale_px
        maps[:, rows, cols] = np.array(
            [1.0, np.cos(two_theta), np.sin(two_theta), width], dtype=np.float32
        )[:, None]
    return maps


def supervised_pixels(
    grasps: np.ndarray, negatives: np.ndarray, object_pixels: np.ndarray
) -> np.ndarray:
    """``(H, W) bool``: the pixels ``--unlabelled ignored`` trains on (module docstring):
    off the objects of ``object_pixels (H, W) bool``, or in the centre third of one of the
    rectangles ``grasps (N, 5)`` or ``negatives (M, 5)``."""
    supervised = ~np.asarray(object_pixels, dtype=bool)
    shape_hw = supervised.shape
    for third in centre_third(
        np.concatenate([np.reshape(grasps, (-1, 5)), np.reshape(negatives, (-1, 5))])
    ):
        rows, cols = rectangle_pixels(third, shape_hw)
        supervised[rows, cols] = True
    return supervised
