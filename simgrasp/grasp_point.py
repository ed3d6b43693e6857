"""From an image rectangle to a 3D grasp in the camera frame (paper, "Robotic Experiments").

- Grasp point: the minimum-depth point inside the chosen rectangle (after a 3x3 median filter,
  so one noisy pixel does not decide), moved along the jaw axis to the rectangle's centre line
  so the object sits between the fingers.
- Grasp vector: the mean surface normal in a small window around the grasp point; the
  approach direction is its negation (the gripper moves into the surface).
- Jaw axis: the rectangle's jaw direction (theta) lifted into 3D at the grasp point's depth
  and made orthogonal to the approach.
- Opening: the rectangle width converted to metres at the grasp point's depth, plus a margin.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from simgrasp.grasp import jaw_axis, rectangle_corners
from simgrasp.grasp_pose import GraspPose
from simgrasp.sim.camera import CameraIntrinsics, point_cloud, surface_normals


@dataclass(frozen=True)
class GraspPointConfig:
    """Parameters of the rectangle -> 3D grasp conversion.

    Attributes:
        normal_window_px: half-size of the square window of normals averaged [px].
        opening_margin_m: added to the rectangle's width in metres [m].
        min_valid_pixels: fewer valid depth pixels than this inside the rectangle means no depth.
    """

    normal_window_px: int = 4
    opening_margin_m: float = 0.02
    min_valid_pixels: int = 5


class NoDepthError(RuntimeError):
    """The rectangle has no usable depth (e.g. it lies on a transparent object)."""


def rectangle_mask(rect: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """``(H, W)`` bool mask of the pixels inside rectangle ``(5,)``."""
    mask = np.zeros(shape, dtype=np.uint8)
    corners = np.round(rectangle_corners(rect)[0]).astype(np.int32)
    cv2.fillConvexPoly(mask, corners, 1)
    return mask.astype(bool)


def grasp_from_rectangle(
    rect: np.ndarray,
    depth_m: np.ndarray,
    intrinsics: CameraIntrinsics,
    config: GraspPointConfig = GraspPointConfig(),
) -> GraspPose:
    """The camera-frame :class:`GraspPose` of image rectangle ``rect (5,)`` on ``depth_m (H, W)``.

    Raises :class:`NoDepthError` if the rectangle holds too few valid depth pixels.
    """
    rect = np.asarray(rect, dtype=np.float64).reshape(5)
    depth = depth_m.astype(np.float32)
    valid = np.isfinite(depth)
    filled = np.where(valid, depth, np.float32(1e3))
    smoothed = cv2.medianBlur(filled, 3)
    inside = rectangle_mask(rect, depth.shape) & valid & (smoothed < 1e2)
    if inside.sum() < config.min_valid_pixels:
        raise NoDepthError(f"only {int(inside.sum())} valid depth pixels inside the rectangle")
    rows, cols = np.nonzero(inside)
    best = int(np.argmin(smoothed[rows, cols]))
    row, col = int(rows[best]), int(cols[best])

    points = point_cloud(depth, intrinsics)
    p_min = points[row, col]
    jaw_image = jaw_axis(rect[4])
    ends_px = np.stack([rect[:2] - jaw_image, rect[:2] + jaw_image])
    ends = intrinsics.deproject(ends_px, np.full(2, p_min[2]))
    jaw = ends[1] - ends[0]
    centre_on_plane = intrinsics.deproject(rect[None, :2], np.array([p_min[2]]))[0]

    approach = _mean_approach(points, row, col, config.normal_window_px)
    jaw = jaw - approach * float(jaw @ approach)
    jaw /= np.linalg.norm(jaw)
    position = p_min + jaw * float((centre_on_plane - p_min) @ jaw)
    opening = rect[2] * intrinsics.metres_per_pixel(p_min[2]) + config.opening_margin_m
    return GraspPose(position, approach, jaw, opening)


def _mean_approach(points: np.ndarray, row: int, col: int, half: int) -> np.ndarray:
    """Negated mean camera-facing normal in the window around pixel (row, col)."""
    window = points[
        max(row - half - 1, 0) : row + half + 2, max(col - half - 1, 0) : col + half + 2
    ]
    normals = surface_normals(window).reshape(-1, 3)
    normals = normals[np.all(np.isfinite(normals), axis=1)]
    if len(normals) == 0:
        # No neighbourhood: approach along the viewing ray.
        ray = points[row, col]
        return ray / np.linalg.norm(ray)
    mean = normals.mean(axis=0)
    return -mean / np.linalg.norm(mean)
