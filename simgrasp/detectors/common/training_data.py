"""Training batches: a dataset's detector inputs, augmented online, with their grasps."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from simgrasp.data.augment import AugmentConfig, augment
from simgrasp.data.cornell import CornellDataset
from simgrasp.detectors.common.input import centre_crop, make_detector_input


class TrainingImages:
    """Samples ``indices`` of ``dataset`` as detector inputs, kept in memory after first use.

    Each :meth:`batch` draws a fresh augmentation per image from the RNG passed in, or takes
    the plain centre crop when ``augmentation`` is None.

    Args:
        input_mode: ``"rgb"`` or ``"rgd"``; inputs are built by
            :func:`simgrasp.detectors.common.input.make_detector_input`.
        crop_size_px: side of the images served (the network input).
    """

    def __init__(
        self,
        dataset: CornellDataset,
        indices: Sequence[int] | np.ndarray,
        input_mode: str,
        crop_size_px: int,
        augmentation: AugmentConfig | None,
    ) -> None:
        self.dataset = dataset
        self.indices = np.asarray(indices, dtype=np.int64)
        self.input_mode = input_mode
        self.crop_size_px = crop_size_px
        self.augmentation = augmentation
        if augmentation is not None and augmentation.crop_size_px != crop_size_px:
            raise ValueError("the augmentation crop must be the network input size")
        self._cache: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def __len__(self) -> int:
        return len(self.indices)

    def _load(self, position: int) -> tuple[np.ndarray, np.ndarray]:
        index = int(self.indices[position])
        if index not in self._cache:
            sample = self.dataset[index]
            image = make_detector_input(sample.rgb, sample.depth_m, self.input_mode)
            self._cache[index] = (image, sample.grasps)
        return self._cache[index]

    def example(self, position: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """``(image (S, S, 3) uint8, grasps (N, 5))`` of the ``position``-th training sample."""
        image, grasps = self._load(position)
        if self.augmentation is not None:
            return augment(image, grasps, self.augmentation, rng)
        crop, offset = centre_crop(image, self.crop_size_px)
        moved = grasps - np.array([*offset, 0.0, 0.0, 0.0])
        inside = np.all((moved[:, :2] >= -0.5) & (moved[:, :2] < self.crop_size_px - 0.5), axis=1)
        return crop, moved[inside]

    def batch(
        self, positions: Sequence[int] | np.ndarray, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(images (B, S, S, 3) uint8, gt_rects (G, 5), gt_image (G,))`` for a matcher."""
        examples = [self.example(int(p), rng) for p in positions]
        images = np.stack([image for image, _ in examples])
        gt_rects = np.concatenate([rects for _, rects in examples]).reshape(-1, 5)
        gt_image = np.concatenate([np.full(len(r), i) for i, (_, r) in enumerate(examples)])
        return images, gt_rects, gt_image.astype(np.int64)
