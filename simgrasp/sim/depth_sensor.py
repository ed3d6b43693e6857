"""Depth-sensor models applied to the renderer's exact depth: ``ideal`` and ``kinect``.

A model takes the exact z-depth, the camera-frame surface normals and the geoms seen at each
pixel, and returns what the sensor would report (NaN = no return). Models register in
:data:`DEPTH_SENSORS`; the CLI's ``--depth-sensor`` choices come from it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import cv2
import numpy as np

from simgrasp.camera_model import CameraFrame, point_cloud, surface_normals
from simgrasp.registry import Registry
from simgrasp.sim.world import World


@dataclass(frozen=True)
class DepthInput:
    """What a depth model sees of one frame.

    Attributes:
        depth_m: ``(H, W)`` exact z-depth [m], NaN where nothing was hit.
        normals_camera: ``(H, W, 3)`` unit surface normals in the camera frame (facing it).
        points_camera: ``(H, W, 3)`` camera-frame points [m].
        transparent: ``(H, W)`` bool, pixels that show a transparent object.
    """

    depth_m: np.ndarray
    normals_camera: np.ndarray
    points_camera: np.ndarray
    transparent: np.ndarray


DepthModel = Callable[[DepthInput, np.random.Generator], np.ndarray]
DEPTH_SENSORS: Registry[DepthModel] = Registry("depth sensor")


def get_depth_sensor(name: str) -> DepthModel:
    """The depth model called ``name``; a :class:`UserError` lists the valid names."""
    return DEPTH_SENSORS.lookup(name)


@DEPTH_SENSORS.add("ideal")
def ideal_depth(frame: DepthInput, rng: np.random.Generator) -> np.ndarray:
    """Exact depth, everything visible returns (the glass too)."""
    del rng
    return frame.depth_m.astype(np.float32, copy=True)


#: Kinect-like parameters: axial noise sigma(z) = A + B (z - Z0)^2 [m] (the shape reported for
#: structured-light Kinect sensors), no return beyond MAX_INCIDENCE_DEG between the ray and the
#: surface normal, and none through transparent surfaces. The noise is spatially correlated
#: over KINECT_NOISE_CORRELATION_PX (a Gaussian of that standard deviation [px] of this
#: camera): a structured-light sensor matches its speckle pattern over a window of about
#: 9 x 9 of its own pixels (0.09 degrees each, 0.8 degrees in all), so neighbouring depths
#: share their error; this camera's pixels are 0.0625 degrees.
KINECT_NOISE_A_M = 0.0012
KINECT_NOISE_B_PER_M = 0.0019
KINECT_NOISE_Z0_M = 0.4
KINECT_MAX_INCIDENCE_DEG = 78.0
KINECT_NOISE_CORRELATION_PX = 3.0


def correlated_noise(
    shape: tuple[int, ...], correlation_px: float, rng: np.random.Generator
) -> np.ndarray:
    """Zero-mean, unit-variance Gaussian noise ``shape (H, W)`` whose neighbouring pixels are
    correlated: white noise blurred by a Gaussian of ``correlation_px`` [px], rescaled by
    the blur's exact attenuation so that every pixel keeps unit variance (borders replicate)."""
    white = rng.standard_normal(shape)
    size = 2 * int(np.ceil(3 * correlation_px)) + 1
    blurred = cv2.GaussianBlur(white, (size, size), correlation_px, borderType=cv2.BORDER_REFLECT)
    kernel = cv2.getGaussianKernel(size, correlation_px)
    return blurred / float(np.sum(kernel**2))  # the 2D kernel's L2 norm: (1D L2 norm)^2


@DEPTH_SENSORS.add("kinect")
def kinect_depth(frame: DepthInput, rng: np.random.Generator) -> np.ndarray:
    """Noise growing with distance, no depth at grazing angles and on transparent objects."""
    depth = frame.depth_m.astype(np.float64)
    sigma = KINECT_NOISE_A_M + KINECT_NOISE_B_PER_M * (depth - KINECT_NOISE_Z0_M) ** 2
    noise = correlated_noise(depth.shape, KINECT_NOISE_CORRELATION_PX, rng)
    noisy = depth + noise * np.nan_to_num(sigma)
    rays = frame.points_camera / np.linalg.norm(frame.points_camera, axis=-1, keepdims=True)
    cos_incidence = np.abs(np.sum(rays * frame.normals_camera, axis=-1))
    grazing = cos_incidence < np.cos(np.deg2rad(KINECT_MAX_INCIDENCE_DEG))
    missing = frame.transparent | grazing | ~np.isfinite(cos_incidence)
    return np.where(missing, np.nan, noisy).astype(np.float32)


def sense(frame: CameraFrame, world: World, sensor: str, rng: np.random.Generator) -> np.ndarray:
    """The depth ``(H, W)`` [m] the sensor model reports for a rendered frame of ``world``
    (its transparent objects seen through)."""
    transparent_geoms = frozenset().union(
        *(body.geom_ids for body in world.objects if body.asset.transparent)
    )
    return sense_frame(frame, sensor, rng, transparent_geoms)


def sense_frame(
    frame: CameraFrame,
    sensor: str,
    rng: np.random.Generator,
    transparent_geoms: frozenset[int] = frozenset(),
) -> np.ndarray:
    """The depth ``(H, W)`` [m] the sensor model ``sensor`` reports for ``frame``, the
    geoms ``transparent_geoms`` being transparent to it."""
    points = point_cloud(frame.depth_m, frame.intrinsics)
    transparent = np.isin(frame.geom_ids, list(transparent_geoms))
    depth_input = DepthInput(frame.depth_m, surface_normals(points), points, transparent)
    return get_depth_sensor(sensor)(depth_input, rng)
