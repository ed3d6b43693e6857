"""A generated Cornell-layout dataset of bars on a table, with known grasps.

Each image shows one bar (a filled rotated rectangle) on a plain table, seen from above by
a camera ``table_depth_m`` away; the bar is ``bar_height_m`` tall in the depth image. Its
ground-truth grasps straddle the bar: jaw axis across the bar, opening = bar thickness plus
``2 * margin``, centred at three points along the bar. For tests, demos and benchmarks where
no real dataset exists; written through :func:`simgrasp.data.cornell.write_sample`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from simgrasp.data.cornell import CornellDataset, write_sample
from simgrasp.grasp.rectangle import rectangle_corners, wrap_angle_deg


@dataclass(frozen=True)
class BarScene:
    """Ranges of the generated scenes (pixels, metres).

    The grasps (opening 44..60 px, plate 24 px) are about the size of Cornell's at 640x480.
    """

    image_hw: tuple[int, int] = (320, 320)
    length_px: tuple[float, float] = (90.0, 150.0)
    thickness_px: tuple[float, float] = (20.0, 36.0)
    centre_jitter_px: float = 60.0
    margin_px: float = 12.0
    plate_px: float = 24.0
    table_depth_m: float = 0.70
    bar_height_m: float = 0.03


def draw_bar(rng: np.random.Generator, scene: BarScene = BarScene()):
    """One scene: ``(rgb (H, W, 3) uint8, depth_m (H, W) float32, grasps (3, 5))``."""
    h, w = scene.image_hw
    centre = np.array([(w - 1) / 2.0, (h - 1) / 2.0]) + rng.uniform(
        -scene.centre_jitter_px, scene.centre_jitter_px, 2
    )
    length, thickness = rng.uniform(*scene.length_px), rng.uniform(*scene.thickness_px)
    bar_theta = rng.uniform(-90.0, 90.0)
    bar = np.array([[*centre, length, thickness, bar_theta]])
    polygon = np.rint(rectangle_corners(bar)[0]).astype(np.int32)

    table = rng.integers(170, 230, size=3)
    rgb = np.empty((h, w, 3), dtype=np.uint8)
    rgb[:] = table
    colour = rng.integers(20, 120, size=3)
    cv2.fillPoly(rgb, [polygon], tuple(int(c) for c in colour))
    depth = np.full((h, w), scene.table_depth_m, dtype=np.float32)
    mask = np.zeros((h, w), dtype=np.uint8)
    cv2.fillPoly(mask, [polygon], 1)
    depth[mask > 0] = scene.table_depth_m - scene.bar_height_m

    along = np.array([np.cos(np.deg2rad(bar_theta)), -np.sin(np.deg2rad(bar_theta))])
    positions = centre + np.outer([-0.25 * length, 0.0, 0.25 * length], along)
    grasp_theta = wrap_angle_deg(bar_theta + 90.0)
    grasps = np.column_stack(
        [
            positions,
            np.full(3, thickness + 2 * scene.margin_px),
            np.full(3, scene.plate_px),
            np.full(3, grasp_theta),
        ]
    )
    return rgb, depth, grasps


def write_bar_dataset(
    root: Path | str,
    num_images: int,
    rng: np.random.Generator,
    num_objects: int | None = None,
    scene: BarScene = BarScene(),
) -> CornellDataset:
    """Write ``num_images`` bar scenes under ``root`` (image ids 100, 101, ...) and open them.

    Image ``i`` shows object ``bar{i % num_objects}`` (default: one object per 2 images).
    """
    num_objects = num_objects or max(1, num_images // 2)
    for i in range(num_images):
        rgb, depth, grasps = draw_bar(rng, scene)
        write_sample(root, 100 + i, rgb, depth, grasps, object_id=f"bar{i % num_objects}")
    return CornellDataset(root)
