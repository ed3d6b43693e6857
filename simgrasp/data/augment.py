"""Online augmentation of a training image and its grasp rectangles (paper, Section IV.A).

One affine map per draw takes the input image to a ``crop_size_px`` square: a crop centred
on the image centre shifted by up to ``max_translation_px`` in x and y, rotated about its
centre by up to ``max_rotation_deg`` either way, then flipped horizontally and/or vertically
(each with probability 1/2). The image is warped once (bilinear, zeros outside) and the
rectangles' corners are mapped by the same matrix, so image and grasps stay consistent; a
rectangle whose centre leaves the crop is dropped. Pixel centres are at integer coordinates
(OpenCV's convention). At test time there is no augmentation, only the centre crop of
:func:`simgrasp.detectors.common.input.centre_crop`.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from simgrasp.grasp.rectangle import rectangle_corners, rectangles_from_corners


@dataclass(frozen=True)
class AugmentConfig:
    """Ranges of the random crop (defaults: the paper's)."""

    crop_size_px: int = 320
    max_translation_px: float = 50.0
    max_rotation_deg: float = 30.0
    flip: bool = True


def crop_transform(
    image_hw: tuple[int, int],
    crop_size_px: int,
    shift_xy: tuple[float, float] = (0.0, 0.0),
    rotation_deg: float = 0.0,
    flip_x: bool = False,
    flip_y: bool = False,
) -> np.ndarray:
    """``(2, 3)`` affine matrix from input pixels to crop pixels.

    ``rotation_deg`` turns the image content counter-clockwise as a viewer sees it, so a
    grasp's ``theta`` grows by ``rotation_deg``.
    """
    centre_in = np.array(
        [(image_hw[1] - 1) / 2.0 + shift_xy[0], (image_hw[0] - 1) / 2.0 + shift_xy[1]]
    )
    centre_out = (crop_size_px - 1) / 2.0
    t = np.deg2rad(rotation_deg)
    # Counter-clockwise on screen with y down: x' = x cos t + y sin t, y' = -x sin t + y cos t.
    rotation = np.array([[np.cos(t), np.sin(t)], [-np.sin(t), np.cos(t)]])
    flips = np.diag([-1.0 if flip_x else 1.0, -1.0 if flip_y else 1.0])
    linear = flips @ rotation
    return np.column_stack([linear, centre_out - linear @ centre_in])


def random_crop_transform(
    image_hw: tuple[int, int], config: AugmentConfig, rng: np.random.Generator
) -> np.ndarray:
    """A random :func:`crop_transform` within ``config``'s ranges."""
    shift = rng.uniform(-config.max_translation_px, config.max_translation_px, size=2)
    rotation = rng.uniform(-config.max_rotation_deg, config.max_rotation_deg)
    flip_x, flip_y = (rng.random(2) < 0.5) & config.flip
    return crop_transform(image_hw, config.crop_size_px, tuple(shift), rotation, flip_x, flip_y)


def apply_transform(
    image: np.ndarray, rects: np.ndarray, transform: np.ndarray, crop_size_px: int
) -> tuple[np.ndarray, np.ndarray]:
    """Warp ``image (H, W, C)`` and ``rects (N, 5)``; drop rects whose centre leaves the crop.

    Returns:
        ``(crop (S, S, C), rects (K, 5))`` with ``S = crop_size_px``.
    """
    crop = cv2.warpAffine(
        image,
        transform,
        (crop_size_px, crop_size_px),
        flags=cv2.INTER_LINEAR,
        borderMode=cv2.BORDER_CONSTANT,
        borderValue=0,
    )
    return crop.reshape((crop_size_px, crop_size_px) + image.shape[2:]), transform_rects(
        rects, transform, crop_size_px
    )


def transform_rects(rects: np.ndarray, transform: np.ndarray, crop_size_px: int) -> np.ndarray:
    """``rects (N, 5)`` mapped by the ``(2, 3)`` ``transform`` into a ``crop_size_px`` crop;
    those whose centre leaves it are dropped."""
    corners = rectangle_corners(rects)  # (N, 4, 2)
    moved = corners @ transform[:, :2].T + transform[:, 2]
    return within_crop(
        rectangles_from_corners(moved) if len(moved) else np.zeros((0, 5)), crop_size_px
    )


def within_crop(rects: np.ndarray, crop_size_px: int) -> np.ndarray:
    """The ``rects (N, 5)`` [crop pixels] whose centre lies inside a ``crop_size_px`` crop."""
    inside = np.all((rects[:, :2] >= -0.5) & (rects[:, :2] < crop_size_px - 0.5), axis=1)
    return rects[inside]


def augment(
    image: np.ndarray, rects: np.ndarray, config: AugmentConfig, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """One random augmentation of ``image (H, W, C)`` and its ``rects (N, 5)``."""
    transform = random_crop_transform(image.shape[:2], config, rng)
    return apply_transform(image, rects, transform, config.crop_size_px)
