"""The table plane, estimated from depth as a robot estimates it (RANSAC, then least squares).

Used by the PCA baseline to segment the object, and by a trial to keep the fingertips clear
of the table it *sees* (never the simulator's table height).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simgrasp.camera_model import CameraIntrinsics, point_cloud


@dataclass(frozen=True)
class PlaneFitConfig:
    """RANSAC settings of the table fit.

    Attributes:
        iterations: plane hypotheses tried.
        inlier_m: a point within this distance of a hypothesis supports it [m].
    """

    iterations: int = 60
    inlier_m: float = 0.003


def fit_table_plane(
    points: np.ndarray, rng: np.random.Generator, config: PlaneFitConfig = PlaneFitConfig()
) -> tuple[np.ndarray, float]:
    """The dominant plane ``n . p = d`` through camera-frame points ``(N, 3)`` [m]: RANSAC
    over ``config.iterations`` hypotheses drawn with ``rng``, refined by a least-squares fit
    to the inliers; the unit normal ``n`` faces the camera (at the origin)."""
    best_count, best = -1, (np.array([0.0, 0.0, -1.0]), 0.0)
    for _ in range(config.iterations):
        sample = points[rng.choice(len(points), size=3, replace=False)]
        normal = np.cross(sample[1] - sample[0], sample[2] - sample[0])
        norm = np.linalg.norm(normal)
        if norm < 1e-9:
            continue
        normal /= norm
        offset = float(normal @ sample[0])
        count = int(np.sum(np.abs(points @ normal - offset) < config.inlier_m))
        if count > best_count:
            best_count, best = count, (normal, offset)
    normal, offset = best
    inliers = points[np.abs(points @ normal - offset) < config.inlier_m]
    centroid = inliers.mean(axis=0)
    normal = np.linalg.svd(inliers - centroid, full_matrices=False)[2][2]
    if normal @ centroid > 0:  # face the camera, which sits at the origin
        normal = -normal
    return normal, float(normal @ centroid)


#: Fewer valid depth pixels than this and no plane is fitted.
MIN_PLANE_POINTS = 100
#: A table plane whose normal is further than this from vertical is not the table [deg].
MAX_TABLE_TILT_DEG = 30.0


@dataclass(frozen=True)
class TablePlane:
    """The plane ``normal . p = offset`` of the table top in the robot frame [m]."""

    normal: np.ndarray
    offset: float

    def height_below_m(self, point_robot_m: np.ndarray) -> float:
        """Height [m] of the plane directly below (or above) ``point_robot_m (3,)``."""
        x, y = float(point_robot_m[0]), float(point_robot_m[1])
        n = self.normal
        return float((self.offset - n[0] * x - n[1] * y) / n[2])

    def height_above_m(self, points_robot_m: np.ndarray) -> np.ndarray:
        """Signed distance [m] of ``points_robot_m (..., 3)`` from the plane, positive on
        the side its normal points to (above the table); shape ``(...)``."""
        n = np.asarray(self.normal, dtype=np.float64)
        return (np.asarray(points_robot_m) @ n - self.offset) / np.linalg.norm(n)


def estimate_table_plane(
    depth_m: np.ndarray,
    intrinsics: CameraIntrinsics,
    T_robot_camera: np.ndarray,
    rng: np.random.Generator,
    config: PlaneFitConfig = PlaneFitConfig(),
) -> TablePlane | None:
    """The table plane seen in ``depth_m (H, W)``, mapped to the robot frame through
    ``T_robot_camera`` (the *estimated* calibration); None when the depth has too few valid
    points or the plane is not roughly horizontal (:data:`MAX_TABLE_TILT_DEG`)."""
    points = point_cloud(depth_m, intrinsics)
    points = points[np.all(np.isfinite(points), axis=-1)]
    if len(points) < MIN_PLANE_POINTS:
        return None
    normal_camera, offset = fit_table_plane(points, rng, config)
    R, t = T_robot_camera[:3, :3], T_robot_camera[:3, 3]
    normal = R @ normal_camera
    offset_robot = offset + float(normal @ t)
    if normal[2] < 0:  # it faces the camera, which looks down: turn it up
        normal, offset_robot = -normal, -offset_robot
    if normal[2] < np.cos(np.deg2rad(MAX_TABLE_TILT_DEG)):
        return None
    return TablePlane(normal, offset_robot)
