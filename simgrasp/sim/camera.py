"""The head RGB-D camera rendered off screen: colour, metric depth and geom segmentation.

The pinhole model it fills in (intrinsics, the capture, deprojection) is
:mod:`simgrasp.camera_model`.

Frames:
- *image*: pixel (u, v), u = column to the right, v = row downwards; pixel centres at integers.
- *camera* (optical, OpenCV-style): x right, y down, z forward along the optical axis [m].
  MuJoCo's own camera frame looks along its -z with +y up; ``R_MJCAM_OPTICAL`` converts.
- ``depth_m`` is the z coordinate in the camera frame (metric z-depth, what
  MuJoCo's depth buffer gives), NaN where there is no return.
"""

from __future__ import annotations

import mujoco
import numpy as np

from simgrasp.camera_model import CameraFrame, CameraIntrinsics
from simgrasp.errors import opengl_backend_error
from simgrasp.sim.offscreen import OffscreenRenderer

#: Rotation from the optical camera frame to MuJoCo's camera frame (and back: it is its own
#: inverse): x stays, y and z flip.
R_MJCAM_OPTICAL = np.diag([1.0, -1.0, -1.0])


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
