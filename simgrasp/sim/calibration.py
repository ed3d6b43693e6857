"""The paper's 4-point camera-robot calibration, done in the simulator as it is done on a robot.

Four coloured marker spheres are placed at robot-frame points ``O + (0,0,0)``, ``O + (L,0,0)``,
``O + (0,L,0)`` and ``O + (L,L,L)`` (Lenz et al.'s choice, L = 0.15 m as in the paper). Each is
found in the rendered RGB image by its colour; its pixel centroid and depth give its centre in
the camera frame; a least-squares rigid transform (Kabsch) maps the camera points onto the
known robot points. The trial maps grasps with this *estimated* ``T_robot_camera``, never the
simulator's true camera pose. The residual is the RMS distance [m] between the mapped camera
points and the robot points; the *error* is what the residual cannot show: the RMS distance
[m] by which the estimated transform misplaces points of the workspace, against the true
camera pose (the simulator knows it; a robot would measure it with a probe).

With a depth sensor named (the ``paper`` protocol: ``kinect``), the markers are found as a
real sensor sees them: the image carries pixel noise (:data:`RGB_NOISE_SIGMA`) and the depth
the sensor model's spatially correlated noise and holes. Measured (``simgrasp calibrate
--seed S``, S = 0-7): residual 0.24-1.98 mm, error 0.49-2.27 mm (exact markers: 0.12 mm and
0.20 mm). The sensor model has no systematic depth bias, so this is the error of noise
alone. Without a sensor the markers are rendered exactly (the ``ideal`` protocol).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import mujoco
import numpy as np

from simgrasp.camera_model import CameraFrame
from simgrasp.sim.camera import RGBDCamera
from simgrasp.sim.depth_sensor import sense_frame
from simgrasp.sim.robot import HEAD_CAMERA, TABLE_XML
from simgrasp.sim.scene import add_cameras
from simgrasp.sim.world import WorldConfig

#: Edge length L [m] of the calibration pattern (the paper used about 15 cm).
CALIBRATION_EDGE_M = 0.15
#: Radius [m] of the marker spheres.
MARKER_RADIUS_M = 0.012
#: The pattern's origin O sits this far from the workspace centre in -x and -y [m].
PATTERN_OFFSET_M = 0.12
#: Marker colours (RGB, 0-255), one per calibration point; rendered unlit so they stay exact.
MARKER_COLOURS = ((255, 0, 0), (0, 255, 0), (0, 0, 255), (255, 255, 0))
#: A pixel belongs to a marker if each channel is within this of the marker's colour.
COLOUR_TOLERANCE = 40
#: Standard deviation of the colour camera's per-pixel noise, per channel [0-255 levels].
RGB_NOISE_SIGMA = 6.0
#: The workspace points the calibration error is measured at: a 3 x 3 x 3 grid over the
#: workspace square, from the table to this height [m].
ERROR_GRID_HEIGHT_M = 0.15


def calibration_points(
    origin_robot_m: np.ndarray, edge_m: float = CALIBRATION_EDGE_M
) -> np.ndarray:
    """``(4, 3)`` robot-frame marker centres [m]: O, O+(L,0,0), O+(0,L,0), O+(L,L,L)."""
    pattern = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 1]], dtype=np.float64) * edge_m
    return np.asarray(origin_robot_m, dtype=np.float64).reshape(1, 3) + pattern


@dataclass(frozen=True)
class Calibration:
    """An estimated camera-robot transform.

    Attributes:
        T_robot_camera: ``(4, 4)`` maps optical-camera-frame points to the robot frame.
        residual_m: RMS fit residual over the calibration points [m].
        point_residuals_m: ``(4,)`` residual per point [m].
        error_m: RMS misplacement of workspace points by ``T_robot_camera`` against the true
            camera pose [m] (NaN when the true pose is not known).
        sensor: the depth sensor the markers were seen with, or None (rendered exactly).
        draw: which of a run's calibration draws this is (None: the run's only one).
    """

    T_robot_camera: np.ndarray
    residual_m: float
    point_residuals_m: np.ndarray
    error_m: float = float("nan")
    sensor: str | None = None
    draw: int | None = None

    def to_robot(self, points_camera: np.ndarray) -> np.ndarray:
        """Robot-frame points ``(N, 3)`` of camera-frame points ``(N, 3)``."""
        p = np.asarray(points_camera, dtype=np.float64).reshape(-1, 3)
        return p @ self.T_robot_camera[:3, :3].T + self.T_robot_camera[:3, 3]

    def as_dict(self) -> dict[str, object]:
        return {
            "T_robot_camera": np.round(self.T_robot_camera, 6).tolist(),
            "residual_mm": round(1000 * self.residual_m, 4),
            "point_residuals_mm": np.round(1000 * self.point_residuals_m, 4).tolist(),
            "error_mm": round(1000 * self.error_m, 4),
            "sensor": self.sensor,
        }


class CalibrationError(RuntimeError):
    """A marker could not be located in the calibration image."""


def fit_rigid_transform(points_from: np.ndarray, points_to: np.ndarray) -> np.ndarray:
    """``(4, 4)`` rigid transform T minimising ``sum |T p_from - p_to|^2`` (Kabsch, no scale)."""
    a = np.asarray(points_from, dtype=np.float64).reshape(-1, 3)
    b = np.asarray(points_to, dtype=np.float64).reshape(-1, 3)
    ca, cb = a.mean(axis=0), b.mean(axis=0)
    u, _, vt = np.linalg.svd((a - ca).T @ (b - cb))
    d = np.sign(np.linalg.det(vt.T @ u.T))
    R = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = cb - R @ ca
    return T


def locate_marker_camera(
    frame: CameraFrame, colour: tuple[int, int, int], radius_m: float = MARKER_RADIUS_M
) -> np.ndarray:
    """Camera-frame centre ``(3,)`` [m] of the marker sphere of ``colour`` in ``frame``.

    The colour mask's centroid gives the pixel; the median depth of the mask's inner pixels
    gives the visible surface; the centre lies one radius further along the viewing ray.
    """
    rgb = frame.rgb.astype(np.int32)
    mask = np.all(np.abs(rgb - np.asarray(colour)[None, None]) <= COLOUR_TOLERANCE, axis=-1)
    mask &= np.isfinite(frame.depth_m)
    if mask.sum() < 4:
        raise CalibrationError(f"marker of colour {colour} not visible in the calibration image")
    rows, cols = np.nonzero(mask)
    pixel = np.array([[cols.mean(), rows.mean()]])
    centre_px = np.round(pixel[0]).astype(int)
    near = (np.abs(rows - centre_px[1]) <= 2) & (np.abs(cols - centre_px[0]) <= 2)
    depth = float(
        np.median(frame.depth_m[rows[near], cols[near]] if near.any() else frame.depth_m[mask])
    )
    surface = frame.intrinsics.deproject(pixel, np.array([depth]))[0]
    return surface + radius_m * surface / np.linalg.norm(surface)


def calibrate_from_frame(frame: CameraFrame, points_robot: np.ndarray) -> Calibration:
    """Estimate ``T_robot_camera`` from one image showing the four markers at ``points_robot``."""
    points_camera = np.stack([locate_marker_camera(frame, colour) for colour in MARKER_COLOURS])
    T = fit_rigid_transform(points_camera, points_robot)
    mapped = points_camera @ T[:3, :3].T + T[:3, 3]
    residuals = np.linalg.norm(mapped - points_robot, axis=1)
    return Calibration(T, float(np.sqrt(np.mean(residuals**2))), residuals)


def calibration_origin_m(config: WorldConfig, table_height_m: float = 0.0) -> np.ndarray:
    """``(3,)`` robot-frame point O of the pattern [m]: its three lower markers rest on the table
    around the workspace, placed so that the raised (L, L, L) marker stays inside the head
    camera's narrow (20 degree) view."""
    centre = config.workspace_center_world_m(table_height_m)
    return centre + np.array([-PATTERN_OFFSET_M, -PATTERN_OFFSET_M, MARKER_RADIUS_M])


def _calibration_model(config: WorldConfig, points_robot: np.ndarray) -> mujoco.MjModel:
    """The table and the head camera (the arm moved out of view) with the four markers."""
    spec = mujoco.MjSpec.from_file(str(TABLE_XML))
    add_cameras(spec, config)
    for i, (point, colour) in enumerate(zip(points_robot, MARKER_COLOURS, strict=True)):
        name = f"calibration_marker_{i}"
        rgba = [c / 255 for c in colour] + [1.0]
        spec.add_material(name=name, rgba=rgba, emission=1.0, specular=0.0, shininess=0.0)
        spec.worldbody.add_geom(
            name=name,
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            size=[MARKER_RADIUS_M, 0, 0],
            pos=point,
            material=name,
            contype=0,
            conaffinity=0,
        )
    return spec.compile()


def workspace_error_m(
    T_robot_camera: np.ndarray, T_robot_camera_true: np.ndarray, config: WorldConfig
) -> float:
    """RMS distance [m] between workspace points and where ``T_robot_camera`` puts them when
    they are seen from the true camera pose (the grid of :data:`ERROR_GRID_HEIGHT_M`)."""
    half = 0.5 * config.workspace_size_m
    cx, cy = config.workspace_center_m
    grid = np.array(
        [
            [cx + dx, cy + dy, z]
            for dx in (-half, 0.0, half)
            for dy in (-half, 0.0, half)
            for z in (0.0, 0.5 * ERROR_GRID_HEIGHT_M, ERROR_GRID_HEIGHT_M)
        ]
    )
    seen = (grid - T_robot_camera_true[:3, 3]) @ T_robot_camera_true[:3, :3]
    mapped = seen @ T_robot_camera[:3, :3].T + T_robot_camera[:3, 3]
    return float(np.sqrt(np.mean(np.sum((mapped - grid) ** 2, axis=1))))


def sensed_frame(frame: CameraFrame, sensor: str, rng: np.random.Generator) -> CameraFrame:
    """``frame`` as the colour camera and the depth sensor ``sensor`` report it: pixel noise
    of :data:`RGB_NOISE_SIGMA` levels, the sensor model's depth."""
    noise = rng.normal(0.0, RGB_NOISE_SIGMA, frame.rgb.shape)
    rgb = np.clip(frame.rgb.astype(np.float64) + noise, 0, 255).astype(np.uint8)
    return replace(frame, rgb=rgb, depth_m=sense_frame(frame, sensor, rng))


def run_calibration(
    config: WorldConfig = WorldConfig(),
    sensor: str | None = None,
    rng: np.random.Generator | None = None,
) -> Calibration:
    """Render the marker pattern from the head camera and estimate ``T_robot_camera``; with
    ``sensor``, the markers are seen through it (noise drawn with ``rng``, default seed 0)."""
    table_height_m = 0.0
    points_robot = calibration_points(calibration_origin_m(config, table_height_m))
    model = _calibration_model(config, points_robot)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    size = config.image_size_px
    with RGBDCamera(model, HEAD_CAMERA, size, size) as camera:
        frame = camera.capture(data)
    if sensor is not None:
        frame = sensed_frame(frame, sensor, rng if rng is not None else np.random.default_rng(0))
    estimate = calibrate_from_frame(frame, points_robot)
    error = workspace_error_m(estimate.T_robot_camera, frame.T_world_camera, config)
    return replace(estimate, error_m=error, sensor=sensor)
