"""Training batches: a dataset's detector inputs, augmented online, with their grasps."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from simgrasp.data.augment import (
    AugmentConfig,
    apply_transform,
    random_crop_transform,
    transform_rects,
    within_crop,
)
from simgrasp.data.cornell import CornellDataset
from simgrasp.data.object_mask import object_mask
from simgrasp.detectors.common.input import centre_crop, make_detector_input

#: What training makes of an image's object pixels that no label speaks for: the paper's
#: ``negative`` (not graspable), or ``ignored`` (no loss there; for sparsely labelled
#: clutter). Each family says how: :mod:`simgrasp.detectors.oriented_anchor.unlabelled`,
#: :func:`simgrasp.detectors.ggcnn.targets.supervised_pixels`.
UNLABELLED_MODES = ("negative", "ignored")


@dataclass(frozen=True)
class TrainingExample:
    """One served training sample, in the crop's pixels.

    Attributes:
        image: ``(S, S, C) uint8`` detector input.
        grasps: ``(N, 5)`` graspable rectangles (``cpos``).
        negatives: ``(M, 5)`` verified ungraspable rectangles (``cneg``).
        object_pixels: ``(S, S) bool``, the pixels in front of the table
            (:mod:`simgrasp.data.object_mask`), or None unless asked for.
    """

    image: np.ndarray
    grasps: np.ndarray
    negatives: np.ndarray
    object_pixels: np.ndarray | None


@dataclass(frozen=True)
class TrainingBatch:
    """A batch for a matcher: ``images (B, S, S, C) uint8``; the ground truths of all images
    concatenated, ``gt_rects (G, 5)`` with ``gt_image (G,)`` saying whose each is; the
    verified negatives likewise (``negative_rects``, ``negative_image``); ``object_pixels
    (B, S, S) bool`` or None."""

    images: np.ndarray
    gt_rects: np.ndarray
    gt_image: np.ndarray
    negative_rects: np.ndarray
    negative_image: np.ndarray
    object_pixels: np.ndarray | None


def _concatenated(rect_sets: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    rects = np.concatenate([r.reshape(-1, 5) for r in rect_sets]).reshape(-1, 5)
    image = np.concatenate([np.full(len(r), i) for i, r in enumerate(rect_sets)])
    return rects, image.astype(np.int64)


def _shifted(rects: np.ndarray, offset_xy: np.ndarray, crop_size_px: int) -> np.ndarray:
    """``rects (N, 5)`` of an image in the pixels of its crop at ``offset_xy``; those whose
    centre is outside the crop dropped."""
    return within_crop(rects.reshape(-1, 5) - np.array([*offset_xy, 0.0, 0.0, 0.0]), crop_size_px)


class TrainingImages:
    """Samples ``indices`` of ``dataset`` as detector inputs, kept in memory after first use.

    Each :meth:`batch` draws a fresh augmentation per image from the RNG passed in, or takes
    the plain centre crop when ``augmentation`` is None; the grasps, the verified negatives
    and (with ``object_regions``) the object mask go through the same map as the image.

    Args:
        input_mode: ``"rgb"`` or ``"rgd"``; inputs are built by
            :func:`simgrasp.detectors.common.input.make_detector_input`.
        crop_size_px: side of the images served (the network input).
        object_regions: also serve each crop's object pixels (fitted on the full depth).
    """

    def __init__(
        self,
        dataset: CornellDataset,
        indices: Sequence[int] | np.ndarray,
        input_mode: str,
        crop_size_px: int,
        augmentation: AugmentConfig | None,
        object_regions: bool = False,
    ) -> None:
        self.dataset = dataset
        self.indices = np.asarray(indices, dtype=np.int64)
        self.input_mode = input_mode
        self.crop_size_px = crop_size_px
        self.augmentation = augmentation
        self.object_regions = object_regions
        if augmentation is not None and augmentation.crop_size_px != crop_size_px:
            raise ValueError("the augmentation crop must be the network input size")
        self._cache: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

    def __len__(self) -> int:
        return len(self.indices)

    def _load(self, position: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(image (H, W, C[+1]) uint8, grasps, negatives)``; with ``object_regions`` the last
        channel of the image is the object mask (0 or 255)."""
        index = int(self.indices[position])
        if index not in self._cache:
            sample = self.dataset[index]
            image = make_detector_input(sample.rgb, sample.depth_m, self.input_mode)
            if self.object_regions:
                mask = object_mask(sample.depth_m).astype(np.uint8) * 255
                image = np.dstack([image, mask])
            self._cache[index] = (image, sample.grasps, sample.negative_grasps)
        return self._cache[index]

    def example(self, position: int, rng: np.random.Generator) -> TrainingExample:
        """The ``position``-th training sample, augmented (or centre-cropped)."""
        image, grasps, negatives = self._load(position)
        size = self.crop_size_px
        if self.augmentation is not None:
            transform = random_crop_transform(image.shape[:2], self.augmentation, rng)
            crop, grasps = apply_transform(image, grasps, transform, size)
            negatives = transform_rects(negatives, transform, size)
        else:
            crop, offset = centre_crop(image, size)
            grasps, negatives = _shifted(grasps, offset, size), _shifted(negatives, offset, size)
        object_pixels = None
        if self.object_regions:
            crop, object_pixels = crop[..., :-1], crop[..., -1] > 127
        return TrainingExample(crop, grasps, negatives, object_pixels)

    def batch(
        self, positions: Sequence[int] | np.ndarray, rng: np.random.Generator
    ) -> TrainingBatch:
        """The samples at ``positions``, each freshly augmented."""
        examples = [self.example(int(p), rng) for p in positions]
        gt_rects, gt_image = _concatenated([e.grasps for e in examples])
        negative_rects, negative_image = _concatenated([e.negatives for e in examples])
        masks = [e.object_pixels for e in examples if e.object_pixels is not None]
        return TrainingBatch(
            np.stack([e.image for e in examples]),
            gt_rects,
            gt_image,
            negative_rects,
            negative_image,
            np.stack(masks) if self.object_regions else None,
        )
