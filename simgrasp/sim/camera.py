"""The head RGB-D camera: intrinsics, off-screen rendering, deprojection and surface normals.

Frames:
- *image*: pixel (u, v), u = column to the right, v = row downwards; pixel centres at integers.
- *camera* (optical, OpenCV-style): x right, y down, z forward along the optical axis [m].
  MuJoCo's own camera frame looks along its -z with +y up; ``R_MJCAM_OPTICAL`` converts.
- ``depth_m`` is the z coordinate in the camera frame (metric z-depth, what
  MuJoCo's depth buffer gives), NaN where there is no return.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from simgrasp.errors import opengl_backend_error
from simgrasp.sim.offscreen import OffscreenRenderer

#: Rotation from the optical camera frame to MuJoCo's camera frame (and back: it is its own
#: inverse): x stays, y and z flip.
R_MJCAM_OPTICAL = np.diag([1.0, -1.0, -1.0])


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


def camera_pose_world(model: mujoco.MjModel, data: mujoco.MjData, camera: str) -> np.ndarray:
    """``(4, 4)`` pose of the *optical* frame of MuJoCo camera ``camera`` in the world."""
    camera_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
    if camera_id < 0:
        raise KeyError(f"no camera named {camera!r} in the model")
    T = np.eye(4)
    T[:3, :3] = data.cam_xmat[camera_id].reshape(3, 3) @ R_MJCAM_OPTICAL
    T[:3, 3] = data.cam_xpos[camera_id]
    return T


class RGBDCamera:
    """Renders RGB, metric depth and geom segmentation from one named camera of a model.

    One renderer (one OpenGL context) per instance; call :meth:`close` or use as a context
    manager when done.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        camera: str,
        width: int | None = None,
        height: int | None = None,
    ) -> None:
        """Render ``width`` x ``height`` pixels (default: the model's off-screen buffer size)."""
        camera_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        if camera_id < 0:
            raise KeyError(f"no camera named {camera!r} in the model")
        self.model = model
        self.camera = camera
        width = int(width or model.vis.global_.offwidth)
        height = int(height or model.vis.global_.offheight)
        self.intrinsics = CameraIntrinsics.from_fovy(
            width, height, float(model.cam_fovy[camera_id])
        )
        self._renderer = open_renderer(model, height, width)

    def capture(self, data: mujoco.MjData) -> CameraFrame:
        """Render the current state of ``data``; depth beyond the far plane becomes NaN."""
        rgb = self._renderer.rgb(data, self.camera)
        depth, segmentation = self._renderer.depth_and_segmentation(data, self.camera)
        far_m = float(self.model.vis.map.zfar * self.model.stat.extent)
        depth[depth >= 0.999 * far_m] = np.nan
        geom_ids = np.where(
            segmentation[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM), segmentation[..., 0], -1
        ).astype(np.int32)
        return CameraFrame(
            rgb=rgb,
            depth_m=depth,
            geom_ids=geom_ids,
            intrinsics=self.intrinsics,
            T_world_camera=camera_pose_world(self.model, data, self.camera),
        )

    def close(self) -> None:
        self._renderer.close()

    def __enter__(self) -> RGBDCamera:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def open_renderer(model: mujoco.MjModel, height: int, width: int) -> OffscreenRenderer:
    """An :class:`~simgrasp.sim.offscreen.OffscreenRenderer`, or a :class:`UserError` naming
    the backends to try."""
    try:
        return OffscreenRenderer(model, height=height, width=width)
    except Exception as error:  # noqa: BLE001 - any GL failure means the same to the user
        raise opengl_backend_error(error) from error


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
