"""From an image rectangle to a 3D grasp in the camera frame (paper, "Robotic Experiments").

- Grasp point: the minimum-depth point inside the chosen rectangle, among the pixels where the
  surface is locally smooth (every normal of its window within ``smooth_deg`` of the window's
  mean normal), so
  a box's corner or a depth edge, whose averaged normal is meaningless, cannot be chosen; the
  depth is median-filtered (3x3) so one noisy pixel does not decide. The point is then moved
  along the jaw axis to where the rectangle centre's viewing ray meets the surface's tangent
  plane, so the object sits between the fingers.
- Grasp vector: the mean surface normal in the window around the grasp point (of the normals
  that agree with the window's median, so a narrow top's side faces do not tilt it); the
  approach direction is its negation (the gripper moves into the surface).
- Jaw axis and opening: the rectangle's jaw ends lifted into 3D onto the level plane through
  the grasp point (or, without a known "up", the surface's tangent plane); the approach is
  then made orthogonal to the jaw axis (the rectangle fixes the jaw: on a steep face, a cup's
  wall, the normal is near horizontal, and making the jaw orthogonal to it instead turned
  every rectangle's jaw to the one direction along the wall); the opening is the ends'
  distance plus a margin.
- A rectangle on a depth hole (a transparent glass) is read, when the robot sees the table
  around the hole, on the level plane at the top that :mod:`.silhouette` measures from the
  hole's outline; the jaws open at least as wide as that outline's object.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from simgrasp.camera_model import CameraIntrinsics, point_cloud, surface_normals
from simgrasp.grasp.outcome import Failure
from simgrasp.grasp.pose import GraspPose
from simgrasp.grasp.rectangle import jaw_axis, rectangle_corners, wrap_angle_deg
from simgrasp.grasp.silhouette import HoleConfig, hole_under, measure_hole_object
from simgrasp.grasp.table_plane import TablePlane


@dataclass(frozen=True)
class GraspPointConfig:
    """Parameters of the rectangle -> 3D grasp conversion.

    Attributes:
        normal_window_px: half-size of the square window of normals averaged [px].
        smooth_deg: a pixel is smooth if its normal is this close to its window's mean [deg].
        consensus_deg: normals this close to the window's median are averaged [deg].
        opening_margin_m: added to the rectangle's width in metres [m].
        min_valid_pixels: fewer valid depth pixels than this inside the rectangle means no depth.
        min_valid_fraction: so does a smaller fraction of the rectangle's pixels (a grasp on a
            transparent glass must not be planned on the table seen around it).
        hole: when a rectangle without depth is read on its depth hole's object instead.
    """

    normal_window_px: int = 4
    smooth_deg: float = 10.0
    consensus_deg: float = 25.0
    opening_margin_m: float = 0.02
    min_valid_pixels: int = 5
    min_valid_fraction: float = 0.3
    hole: HoleConfig = HoleConfig()


#: The robot (and world) frame's downward direction, z up: approaches are limited to a cone
#: around it.
DOWN = np.array([0.0, 0.0, -1.0])
#: The cone's default half-angle: most tilt of an executed approach from straight down [deg].
MAX_APPROACH_TILT_DEG = 15.0


class NoDepthError(RuntimeError):
    """The rectangle has no usable depth (e.g. it lies on a transparent object)."""


def rectangle_mask(rect: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """``(H, W)`` bool mask of the pixels inside rectangle ``(5,)``."""
    mask = np.zeros(shape, dtype=np.uint8)
    corners = np.round(rectangle_corners(rect)[0]).astype(np.int32)
    cv2.fillConvexPoly(mask, corners, 1)
    return mask.astype(bool)


def mean_normals(normals: np.ndarray, half: int) -> tuple[np.ndarray, np.ndarray]:
    """Window means ``(H, W, 3)`` (unit) of camera-frame normals, and whether every pixel of
    the ``(2 half + 1)^2`` window was valid ``(H, W)``."""
    valid = np.all(np.isfinite(normals), axis=-1)
    size = (2 * half + 1, 2 * half + 1)
    summed = cv2.boxFilter(np.where(valid[..., None], normals, 0.0), -1, size, normalize=False)
    count = cv2.boxFilter(valid.astype(np.float64), -1, size, normalize=False)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = summed / np.linalg.norm(summed, axis=-1, keepdims=True)
    return mean, count >= size[0] * size[1] - 0.5


@dataclass(frozen=True)
class DepthSurface:
    """What lifting reads from one depth image whatever the rectangle, computed once per
    image (:meth:`of`) so that many rectangles of a view are lifted without recomputing it.

    Attributes:
        intrinsics: the camera's intrinsics.
        config: the lifting parameters the surface was computed with.
        valid: ``(H, W)`` bool, finite depth.
        smoothed: ``(H, W)`` float32 depth [m], 3 x 3 median, holes at 1 km.
        points: ``(H, W, 3)`` camera-frame points [m].
        normals: ``(H, W, 3)`` camera-frame unit normals (NaN where undefined).
        smooth: ``(H, W)`` bool, pixels whose whole normal window is smooth.
    """

    intrinsics: CameraIntrinsics
    config: GraspPointConfig
    valid: np.ndarray
    smoothed: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    smooth: np.ndarray

    @classmethod
    def of(
        cls,
        depth_m: np.ndarray,
        intrinsics: CameraIntrinsics,
        config: GraspPointConfig = GraspPointConfig(),
    ) -> DepthSurface:
        """The surface of ``depth_m (H, W)`` [m] (NaN for holes)."""
        depth = depth_m.astype(np.float32)
        valid = np.isfinite(depth)
        filled = np.where(valid, depth, np.float32(1e3))
        points = point_cloud(depth, intrinsics)
        normals = surface_normals(points)
        window_normals, full_window = mean_normals(normals, config.normal_window_px)
        agreement = np.sum(normals * window_normals, axis=-1)
        smooth = full_window & (agreement > np.cos(np.deg2rad(config.smooth_deg)))
        # A candidate's whole window must be smooth, so its mean normal mixes no other face.
        window = np.ones((2 * config.normal_window_px + 1,) * 2, dtype=np.uint8)
        smooth = cv2.erode(smooth.astype(np.uint8), window).astype(bool)
        return cls(intrinsics, config, valid, cv2.medianBlur(filled, 3), points, normals, smooth)


def grasp_from_rectangle(
    rect: np.ndarray,
    depth_m: np.ndarray,
    intrinsics: CameraIntrinsics,
    config: GraspPointConfig = GraspPointConfig(),
    up_camera: np.ndarray | None = None,
) -> GraspPose:
    """The camera-frame :class:`GraspPose` of image rectangle ``rect (5,)`` on ``depth_m (H, W)``
    (:func:`grasp_on_surface` on the image's :class:`DepthSurface`)."""
    return grasp_on_surface(rect, DepthSurface.of(depth_m, intrinsics, config), up_camera)


def grasp_on_surface(
    rect: np.ndarray, surface: DepthSurface, up_camera: np.ndarray | None = None
) -> GraspPose:
    """The camera-frame :class:`GraspPose` of image rectangle ``rect (5,)`` on ``surface``.

    ``up_camera``: the table's upward normal in the camera frame, when known (from the
    calibration). The rectangle is then read on the level plane through the grasp point
    (a grasp rectangle is drawn as a level jaw), which a noisy normal on a narrow rim
    cannot tilt; without it, on the surface's tangent plane. Raises :class:`NoDepthError`
    if the rectangle holds too few valid depth pixels.
    """
    rect = np.asarray(rect, dtype=np.float64).reshape(5)
    config, intrinsics = surface.config, surface.intrinsics
    points, normals, smoothed = surface.points, surface.normals, surface.smoothed
    in_rectangle = rectangle_mask(rect, smoothed.shape)
    inside = in_rectangle & surface.valid & (smoothed < 1e2)
    fraction = inside.sum() / max(int(in_rectangle.sum()), 1)
    if inside.sum() < config.min_valid_pixels or fraction < config.min_valid_fraction:
        raise NoDepthError(
            f"{int(inside.sum())} of {int(in_rectangle.sum())} pixels in the rectangle have depth"
        )

    candidates = inside & surface.smooth if np.any(inside & surface.smooth) else inside
    rows, cols = np.nonzero(candidates)
    best = int(np.argmin(smoothed[rows, cols]))
    row, col = int(rows[best]), int(cols[best])

    p_min = points[row, col]
    approach = -consensus_normal(normals, row, col, config.normal_window_px, config.consensus_deg)
    if not np.all(np.isfinite(approach)):  # no neighbourhood: approach along the viewing ray
        approach = p_min / np.linalg.norm(p_min)
    # The rectangle is read on a plane through p_min: its centre fixes the grasp point along
    # the jaw, its jaw ends the jaw axis and the opening (measured in 3D, so a jaw pointing
    # away from the camera is not foreshortened).
    plane_normal = -approach if up_camera is None else np.asarray(up_camera, dtype=np.float64)
    jaw_image = jaw_axis(rect[4])
    half_jaw = jaw_image * rect[2] / 2.0
    centre, end_a, end_b = on_plane(
        np.stack([rect[:2], rect[:2] - half_jaw, rect[:2] + half_jaw]),
        p_min,
        plane_normal,
        intrinsics,
    )
    jaw = (end_b - end_a) / np.linalg.norm(end_b - end_a)
    # The rectangle fixes the jaw; the normal gives the approach in the plane across it (on a
    # cup's wall the normal is near horizontal: orthogonalising the jaw against it instead
    # would turn every rectangle's jaw to the one direction along the wall).
    across = approach - jaw * float(approach @ jaw)
    approach = across / np.linalg.norm(across) if np.linalg.norm(across) > 1e-9 else -plane_normal
    position = p_min + jaw * float((centre - p_min) @ jaw)
    opening = float(np.linalg.norm(end_b - end_a)) + config.opening_margin_m
    return GraspPose(position, approach, jaw, opening)


def robot_grasp(
    rect: np.ndarray,
    surface: DepthSurface,
    T_robot_camera: np.ndarray,
    max_tilt_deg: float = MAX_APPROACH_TILT_DEG,
    table: TablePlane | None = None,
) -> GraspPose | Failure:
    """The rectangle ``rect (5,)`` on the view's depth ``surface`` lifted to a 3D grasp in the
    robot frame through ``T_robot_camera (4, 4)`` (optical camera frame -> robot frame, z up),
    its jaw levelled and its approach limited to ``max_tilt_deg`` from straight down; or why
    it cannot be (``no_depth``, ``no_grasp_pose``). A rectangle without depth is read on its
    depth hole's object (:func:`grasp_over_hole`) when the robot's ``table`` (robot frame) is
    given."""
    up_camera = -T_robot_camera[:3, :3].T @ DOWN
    try:
        grasp_camera = grasp_on_surface(rect, surface, up_camera)
    except NoDepthError:
        over_hole = None if table is None else grasp_over_hole(rect, surface, T_robot_camera, table)
        if over_hole is None:
            return Failure.NO_DEPTH
        grasp_camera = over_hole
    return robot_grasp_from_pose(grasp_camera, T_robot_camera, max_tilt_deg)


def grasp_over_hole(
    rect: np.ndarray, surface: DepthSurface, T_robot_camera: np.ndarray, table: TablePlane
) -> GraspPose | None:
    """The camera-frame grasp of rectangle ``rect (5,)`` on the object whose depth hole it
    lies on (:func:`~simgrasp.grasp.silhouette.measure_hole_object`): read on the level plane
    at the object's top, approached straight down, the jaws at least as wide open as the
    object; None when the hole is not an object standing alone on ``table`` (robot frame)."""
    rect = np.asarray(rect, dtype=np.float64).reshape(5)
    hole = hole_under(rectangle_mask(rect, surface.valid.shape), surface.valid)
    if hole is None:
        return None
    found = measure_hole_object(
        hole,
        surface.points,
        surface.valid,
        surface.intrinsics,
        T_robot_camera,
        table,
        surface.config.hole,
    )
    if found is None:
        return None
    R, eye = T_robot_camera[:3, :3], T_robot_camera[:3, 3]
    up_camera = R.T @ (table.normal / np.linalg.norm(table.normal))
    # The level plane of the top, up_camera . p = top in the camera frame (at the origin).
    top = found.height_m - float(table.height_above_m(eye))
    half_jaw = jaw_axis(rect[4]) * rect[2] / 2.0
    centre, end_a, end_b = on_plane(
        np.stack([rect[:2], rect[:2] - half_jaw, rect[:2] + half_jaw]),
        up_camera * top,
        up_camera,
        surface.intrinsics,
    )
    jaw = (end_b - end_a) / np.linalg.norm(end_b - end_a)
    opening = max(float(np.linalg.norm(end_b - end_a)), found.width_m)
    return GraspPose(centre, -up_camera, jaw, opening + surface.config.opening_margin_m)


def robot_grasp_from_pose(
    grasp_camera: GraspPose,
    T_robot_camera: np.ndarray,
    max_tilt_deg: float = MAX_APPROACH_TILT_DEG,
) -> GraspPose | Failure:
    """A grasp in the optical camera frame mapped to the robot frame, its jaw levelled and its
    approach limited to ``max_tilt_deg`` from straight down (the cone the arm executes
    reliably: a 6-DoF policy's grasp outside it is turned into it, as a lifted rectangle's
    is); ``no_grasp_pose`` if it is not finite."""
    if not grasp_camera.is_finite():
        return Failure.NO_GRASP_POSE
    grasp = (
        grasp_camera.transformed(T_robot_camera)
        .with_level_jaw(DOWN)
        .with_tilt_limit(DOWN, np.deg2rad(max_tilt_deg))
    )
    return grasp if grasp.is_finite() else Failure.NO_GRASP_POSE


def on_plane(
    pixels: np.ndarray, point: np.ndarray, normal: np.ndarray, intrinsics: CameraIntrinsics
) -> np.ndarray:
    """Camera-frame points ``(N, 3)`` where the viewing rays of ``pixels (N, 2)`` meet the
    plane through ``point`` orthogonal to ``normal``; ``point`` where a ray is parallel."""
    rays = intrinsics.deproject(pixels, np.ones(len(pixels)))
    along = rays @ normal
    parallel = np.abs(along) < 1e-6
    scale = float(point @ normal) / np.where(parallel, 1.0, along)
    return np.where(parallel[:, None], point, rays * scale[:, None])


def consensus_normal(
    normals: np.ndarray, row: int, col: int, half: int, consensus_deg: float
) -> np.ndarray:
    """The mean of the window's normals that lie within ``consensus_deg`` of their median.

    On a narrow feature (a 7 mm wrench handle, a rim) the window mixes the top with side
    faces; the component-wise median follows the majority, so the side faces drop out.
    NaN ``(3,)`` when the window holds no normal.
    """
    window = normals[max(row - half, 0) : row + half + 1, max(col - half, 0) : col + half + 1]
    window = window.reshape(-1, 3)
    window = window[np.all(np.isfinite(window), axis=1)]
    if len(window) == 0:
        return np.full(3, np.nan)
    median = np.median(window, axis=0)
    median /= np.linalg.norm(median)
    agreeing = window[window @ median > np.cos(np.deg2rad(consensus_deg))]
    mean = agreeing.mean(axis=0) if len(agreeing) else median
    return mean / np.linalg.norm(mean)


def pose_rectangles(
    position_m: np.ndarray,
    jaw_axis_camera: np.ndarray,
    opening_m: np.ndarray,
    intrinsics: CameraIntrinsics,
    plate_m: float,
) -> np.ndarray:
    """Image rectangles ``(N, 5)`` [px, deg] of 6-DoF grasps in the optical camera frame: the
    centre is the grasp point's pixel, the jaw ends (the point +- half the opening along the
    jaw axis) give ``w`` and ``theta``, and ``h`` is one finger plate (``plate_m`` [m]) at the
    grasp point's depth. How a grasp pose is selected (the paper's rule) and judged by the
    rectangle metric (Det./Tr.), the way a lifted rectangle is.
    """
    position = np.asarray(position_m, dtype=np.float64).reshape(-1, 3)
    jaw = np.asarray(jaw_axis_camera, dtype=np.float64).reshape(-1, 3)
    half = 0.5 * np.asarray(opening_m, dtype=np.float64).reshape(-1, 1) * jaw
    centre = intrinsics.project(position)
    a, b = intrinsics.project(position - half), intrinsics.project(position + half)
    d = b - a
    w = np.linalg.norm(d, axis=1)
    theta = -np.degrees(np.arctan2(d[:, 1], d[:, 0]))
    h = plate_m * intrinsics.fx / position[:, 2]
    return np.column_stack([centre, w, h, np.atleast_1d(wrap_angle_deg(theta))])
