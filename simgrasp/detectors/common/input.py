"""The detector's input image: RGB, or RGD (depth in the blue channel), and its centre crop.

This module is the one place that turns a sensor's ``rgb (H, W, 3) uint8`` and
``depth_m (H, W) float32`` into what the network sees, for Cornell data, simulated data and
the live loop alike.

RGD normalisation (per image): the blue channel is replaced by
``round(255 * (d - d_min) / (d_max - d_min))`` where ``d_min`` and ``d_max`` are the minimum
and maximum *valid* depth of the whole image passed in (valid: finite and > 0 m). Near is
dark, far is bright. Holes (NaN, inf, <= 0: the sensor returned nothing) are filled with
``d_max``, i.e. they look like the farthest surface in view (background), which is what a
depth camera's misses on edges and transparent objects mostly are. A flat image
(``d_max == d_min``) or one without any valid depth gives a blue channel of zeros.
Per-image min/max makes the channel independent of the depth unit and of the camera height,
so Cornell's millimetre point clouds and the simulator's metres look alike.
"""

from __future__ import annotations

import numpy as np

from simgrasp.errors import UserError

#: Input modes of the detector: the colour image, or red-green-depth.
INPUT_MODES = ("rgb", "rgd")


def check_input_mode(mode: str) -> str:
    """Return ``mode`` if it is one of :data:`INPUT_MODES`, else raise :class:`UserError`."""
    if mode not in INPUT_MODES:
        raise UserError(f"unknown input mode {mode!r}; valid modes: {', '.join(INPUT_MODES)}")
    return mode


def normalise_depth(depth_m: np.ndarray) -> np.ndarray:
    """Depth ``(H, W)`` [m] -> ``(H, W) uint8`` by per-image min/max (see the module docstring)."""
    depth = np.asarray(depth_m, dtype=np.float64)
    valid = np.isfinite(depth) & (depth > 0)
    if not valid.any():
        return np.zeros(depth.shape, dtype=np.uint8)
    lo, hi = float(depth[valid].min()), float(depth[valid].max())
    if hi <= lo:
        return np.zeros(depth.shape, dtype=np.uint8)
    filled = np.where(valid, depth, hi)
    return np.clip(np.rint((filled - lo) * (255.0 / (hi - lo))), 0, 255).astype(np.uint8)


def make_detector_input(rgb: np.ndarray, depth_m: np.ndarray | None, mode: str) -> np.ndarray:
    """The detector's input image ``(H, W, 3) uint8``.

    Args:
        rgb: ``(H, W, 3) uint8`` colour image, channels in R, G, B order.
        depth_m: ``(H, W)`` depth [m], NaN where the sensor returned nothing; ignored (may be
            None) in ``"rgb"`` mode.
        mode: ``"rgb"`` (the image as is) or ``"rgd"`` (blue replaced by
            :func:`normalise_depth`).
    """
    check_input_mode(mode)
    rgb = np.asarray(rgb)
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise ValueError(f"rgb must be (H, W, 3) uint8, got {rgb.shape} {rgb.dtype}")
    if mode == "rgb":
        return rgb.copy()
    if depth_m is None or np.shape(depth_m) != rgb.shape[:2]:
        raise ValueError(f"rgd input needs depth_m of shape {rgb.shape[:2]}")
    out = rgb.copy()
    out[:, :, 2] = normalise_depth(depth_m)
    return out


def centre_crop(image: np.ndarray, size_px: int) -> tuple[np.ndarray, np.ndarray]:
    """The ``size_px`` x ``size_px`` centre crop of ``image (H, W, C)``, zero-padded if smaller.

    Pixel (i, j) has its centre at image coordinates (x=j, y=i). The crop starts at pixel
    ``x0 = (W - size_px) // 2``, ``y0 = (H - size_px) // 2`` (negative where the image is
    smaller and zeros are padded), so a point at crop coordinates ``p`` is at ``p + offset``
    in the input image. No resizing: the detector sees the input's native pixel scale.

    Returns:
        ``(crop (size_px, size_px, C), offset_xy (2,) float64)``.
    """
    height, width = image.shape[:2]
    x0, y0 = (width - size_px) // 2, (height - size_px) // 2
    crop = np.zeros((size_px, size_px) + image.shape[2:], dtype=image.dtype)
    src_x, src_y = max(x0, 0), max(y0, 0)
    dst_x, dst_y = src_x - x0, src_y - y0
    w = min(width - src_x, size_px - dst_x)
    h = min(height - src_y, size_px - dst_y)
    crop[dst_y : dst_y + h, dst_x : dst_x + w] = image[src_y : src_y + h, src_x : src_x + w]
    return crop, np.array([x0, y0], dtype=np.float64)
