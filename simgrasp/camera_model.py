"""The pinhole camera model: intrinsics, one RGB-D capture, deprojection and surface normals.

Pure geometry on arrays, no renderer: :mod:`simgrasp.sim.camera` renders the captures.

Frames:
- *image*: pixel (u, v), u = column to the right, v = row downwards; pixel centres at integers.
- *camera* (optical, OpenCV-style): x right, y down, z forward along the optical axis [m].
- ``depth_m`` is the z coordinate in the camera frame (metric z-depth), NaN where there is
  no return.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics [px] of an image ``width`` x ``height``; square pixels, no skew."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    @classmethod
    def from_fovy(cls, width: int, height: int, fovy_deg: float) -> CameraIntrinsics:
        """Intrinsics of a MuJoCo camera: ``fovy`` is the full vertical field of view [deg]."""
        f = 0.5 * height / np.tan(np.deg2rad(fovy_deg) / 2.0)
        return cls(width, height, float(f), float(f), (width - 1) / 2.0, (height - 1) / 2.0)

    def matrix(self) -> np.ndarray:
        """``(3, 3)`` camera matrix K."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def project(self, points_camera: np.ndarray) -> np.ndarray:
        """Pixels ``(N, 2)`` of camera-frame points ``(N, 3)`` [m]."""
        p = np.asarray(points_camera, dtype=np.float64).reshape(-1, 3)
        return np.column_stack(
            [self.fx * p[:, 0] / p[:, 2] + self.cx, self.fy * p[:, 1] / p[:, 2] + self.cy]
        )

    def deproject(self, pixels: np.ndarray, depth_m: np.ndarray) -> np.ndarray:
        """Camera-frame points ``(N, 3)`` [m] of pixels ``(N, 2)`` at z-depths ``(N,)`` [m]."""
        px = np.asarray(pixels, dtype=np.float64).reshape(-1, 2)
        z = np.asarray(depth_m, dtype=np.float64).reshape(-1)
        return np.column_stack(
            [(px[:, 0] - self.cx) / self.fx * z, (px[:, 1] - self.cy) / self.fy * z, z]
        )

    def metres_per_pixel(self, depth_m: float) -> float:
        """Size [m] of one pixel at z-depth ``depth_m`` [m]."""
        return float(depth_m) / self.fx


@dataclass(frozen=True)
class CameraFrame:
    """One RGB-D capture.

    Attributes:
        rgb: ``(H, W, 3)`` uint8.
        depth_m: ``(H, W)`` float32 z-depth [m], NaN where the sensor returned nothing.
        geom_ids: ``(H, W)`` int32 id of the MuJoCo geom seen at each pixel, -1 for none
            (ground truth from the renderer; policies other than the oracle must not use it).
        intrinsics: the camera's intrinsics.
        T_world_camera: ``(4, 4)`` the *true* pose of the optical camera frame in the world;
            kept for ground truth and tests; the trial maps grasps with the calibrated one.
    """

    rgb: np.ndarray
    depth_m: np.ndarray
    geom_ids: np.ndarray
    intrinsics: CameraIntrinsics
    T_world_camera: np.ndarray


def point_cloud(depth_m: np.ndarray, intrinsics: CameraIntrinsics) -> np.ndarray:
    """Camera-frame points ``(H, W, 3)`` [m] of every pixel; NaN where depth is NaN."""
    height, width = depth_m.shape
    u, v = np.meshgrid(np.arange(width, dtype=np.float64), np.arange(height, dtype=np.float64))
    z = depth_m.astype(np.float64)
    return np.stack(
        [(u - intrinsics.cx) / intrinsics.fx * z, (v - intrinsics.cy) / intrinsics.fy * z, z],
        axis=-1,
    )


def surface_normals(points_camera: np.ndarray) -> np.ndarray:
    """Unit normals ``(H, W, 3)`` of an organised point cloud, facing the camera.

    Central differences along image rows and columns, crossed; NaN where a neighbour is
    missing and on the image border.
    """
    du = np.full_like(points_camera, np.nan)
    dv = np.full_like(points_camera, np.nan)
    du[:, 1:-1] = points_camera[:, 2:] - points_camera[:, :-2]
    dv[1:-1] = points_camera[2:] - points_camera[:-2]
    normals = np.cross(du, dv)
    norm = np.linalg.norm(normals, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        normals = normals / norm
    # Face the camera: the normal and the ray to the camera (-p) must agree.
    facing = np.sum(normals * points_camera, axis=-1, keepdims=True) > 0
    return np.where(facing, -normals, normals)
