"""An object the depth sensor cannot see, measured from the outline of its depth hole.

A Kinect-like sensor returns no depth on a transparent glass (the paper, "Robotic
Experiments": its RGD model "will not work well" there, and its ``glass*`` row is run with
the RGB model). The hole the object leaves in the depth image is its silhouette, and the
table around it is seen. Every viewing ray through the hole is cast onto the table plane: its
*shadow* there. For an upright object standing alone on the table, whose depth along the view
equals its width across it (a round footprint), with the camera at height ``h`` above the
table and distances measured on the table from the point below the camera:

- the shadow's near edge ``r_near`` is the base's near edge (on the table, not magnified);
- the shadow's far edge ``r_far`` and its width ``L`` across the view are the top's far edge
  and width, magnified by ``k = h / (h - H)`` (``H``: the object's height).

So ``r_far = (r_near + D) k`` and ``L = D k`` give ``k = (r_far - L) / r_near``,
``H = h (1 - 1 / k)`` and the width ``D = L / k``. An object whose top is wider than its base
(the glass) comes out a little low, by about the flare.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from simgrasp.camera_model import CameraIntrinsics
from simgrasp.grasp.table_plane import TablePlane


@dataclass(frozen=True)
class HoleConfig:
    """When a depth hole is read as an object standing alone on the table.

    Attributes:
        ring_px: the ring of pixels around the hole that must show the table [px].
        table_tolerance_m: a ring point this close to the table plane is on the table [m].
        min_table_fraction: the share of the ring's valid points that must be on the table.
        min_height_m: a lower estimated top is not an object [m].
    """

    ring_px: int = 3
    table_tolerance_m: float = 0.015
    min_table_fraction: float = 0.6
    min_height_m: float = 0.005


@dataclass(frozen=True)
class HoleObject:
    """An object measured from its depth hole (robot frame, z up).

    Attributes:
        height_m: its top above the table [m].
        width_m: its width across the view [m].
    """

    height_m: float
    width_m: float


def hole_under(rectangle_mask: np.ndarray, valid: np.ndarray) -> np.ndarray | None:
    """``(H, W)`` bool: the connected region of invalid depth (8-connected) that holds most
    of the rectangle's invalid pixels; None if there is none or it touches the image border
    (then it is not one object's outline)."""
    hole = ~valid
    count, labels = cv2.connectedComponents(hole.astype(np.uint8), connectivity=8)
    under = labels[rectangle_mask & hole]
    if count < 2 or len(under) == 0:
        return None
    region = labels == int(np.bincount(under).argmax())
    if region[0].any() or region[-1].any() or region[:, 0].any() or region[:, -1].any():
        return None
    return region


def measure_hole_object(
    hole: np.ndarray,
    points_camera: np.ndarray,
    valid: np.ndarray,
    intrinsics: CameraIntrinsics,
    T_robot_camera: np.ndarray,
    table: TablePlane,
    config: HoleConfig = HoleConfig(),
) -> HoleObject | None:
    """The object whose silhouette is ``hole (H, W)`` bool, from the shadow of its pixels'
    rays on ``table`` (robot frame) through ``T_robot_camera (4, 4)`` (optical camera ->
    robot); None unless the ring around the hole shows the table (``points_camera (H, W, 3)``
    [m] where ``valid``), the camera is above the table and the geometry is consistent."""
    if not _ringed_by_table(hole, points_camera, valid, T_robot_camera, table, config):
        return None
    R, eye = T_robot_camera[:3, :3], T_robot_camera[:3, 3]
    up = table.normal / np.linalg.norm(table.normal)
    camera_height = float(table.height_above_m(eye))
    rows, cols = np.nonzero(hole)
    rays = intrinsics.deproject(np.column_stack([cols, rows]), np.ones(len(rows))) @ R.T
    down_speed = -(rays @ up)
    if camera_height <= 0 or np.any(down_speed <= 1e-6):
        return None
    shadow = rays * (camera_height / down_speed)[:, None]  # from the eye to the table
    shadow -= np.outer(shadow @ up, up)  # horizontal, from the point below the eye
    view = shadow.mean(axis=0)
    view /= np.linalg.norm(view)
    along, across = shadow @ view, shadow @ np.cross(up, view)
    r_near, r_far = float(along.min()), float(along.max())
    width = float(across.max() - across.min())
    magnification = (r_far - width) / r_near
    if not np.isfinite(magnification) or magnification <= 1.0:
        return None
    height = camera_height * (1.0 - 1.0 / magnification)
    if height < config.min_height_m:
        return None
    return HoleObject(height, width / magnification)


def _ringed_by_table(
    hole: np.ndarray,
    points_camera: np.ndarray,
    valid: np.ndarray,
    T_robot_camera: np.ndarray,
    table: TablePlane,
    config: HoleConfig,
) -> bool:
    """Whether most valid points in the ring around ``hole`` lie on ``table``."""
    size = 2 * config.ring_px + 1
    grown = cv2.dilate(hole.astype(np.uint8), np.ones((size, size), np.uint8)).astype(bool)
    ring = grown & ~hole & valid
    if not ring.any():
        return False
    points = points_camera[ring] @ T_robot_camera[:3, :3].T + T_robot_camera[:3, 3]
    distance = np.abs(table.height_above_m(points))
    return bool(np.mean(distance < config.table_tolerance_m) >= config.min_table_fraction)
