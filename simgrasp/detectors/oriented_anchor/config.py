"""Every setting needed to rebuild and run a detector; stored in each checkpoint."""

from __future__ import annotations

import math
from dataclasses import dataclass

from simgrasp.detectors.common.checkpoint_file import settings_from_dict, settings_to_dict
from simgrasp.detectors.common.input import check_input_mode
from simgrasp.detectors.oriented_anchor.anchors import AnchorGrid
from simgrasp.detectors.oriented_anchor.backbones import (
    FEATURE_STRIDES,
    LIGHT_BACKBONE,
    check_backbone,
)
from simgrasp.detectors.oriented_anchor.coding import PAPER_OFFSET_STD, OffsetCoder
from simgrasp.errors import UserError

#: ImageNet statistics on the 0..255 scale; applied to RGD too (its blue channel is depth).
IMAGENET_MEAN = (123.675, 116.28, 103.53)
IMAGENET_STD = (58.395, 57.12, 57.375)


@dataclass(frozen=True)
class DetectorConfig:
    """The detector's architecture and input settings.

    Attributes:
        backbone: a name in :data:`simgrasp.detectors.oriented_anchor.backbones.BACKBONES`.
        feature: ``"c4"`` (stride 16) or ``"c5"`` (stride 32).
        k: oriented anchors per cell (the paper tries 4, 6, 8).
        input_mode: ``"rgb"`` or ``"rgd"`` (see :mod:`simgrasp.detectors.common.input`).
        input_size_px: side of the square network input; other images are centre-cropped.
        anchor_scale: anchor side in strides (1.5: 24 px at C4, 48 px at C5).
        offset_std: offset standardisation ``(x, y, w, h, theta)``.
        pixel_mean, pixel_std: per-channel input normalisation on the 0..255 scale.
    """

    backbone: str = LIGHT_BACKBONE
    feature: str = "c4"
    k: int = 4
    input_mode: str = "rgd"
    input_size_px: int = 320
    anchor_scale: float = 1.5
    offset_std: tuple[float, float, float, float, float] = PAPER_OFFSET_STD
    pixel_mean: tuple[float, float, float] = IMAGENET_MEAN
    pixel_std: tuple[float, float, float] = IMAGENET_STD

    def __post_init__(self) -> None:
        check_backbone(self.backbone, self.feature)
        check_input_mode(self.input_mode)
        if self.k < 1:
            raise UserError(f"k must be a positive number of anchors per cell, got {self.k}")
        for name in ("offset_std", "pixel_mean", "pixel_std"):
            object.__setattr__(self, name, tuple(float(v) for v in getattr(self, name)))

    @property
    def stride_px(self) -> int:
        return FEATURE_STRIDES[self.feature]

    @property
    def anchor_size_px(self) -> float:
        return self.anchor_scale * self.stride_px

    def anchor_grid(self, image_hw: tuple[int, int]) -> AnchorGrid:
        """The anchors of a network input of size ``image_hw`` (ceil(size / stride) cells)."""
        grid = (math.ceil(image_hw[0] / self.stride_px), math.ceil(image_hw[1] / self.stride_px))
        return AnchorGrid(grid, self.stride_px, self.anchor_size_px, self.k)

    def coder(self) -> OffsetCoder:
        return OffsetCoder(self.k, self.offset_std)

    def to_dict(self) -> dict:
        return settings_to_dict(self)

    @classmethod
    def from_dict(cls, values: dict) -> DetectorConfig:
        """Inverse of :meth:`to_dict`; unknown keys raise :class:`UserError`."""
        return settings_from_dict(cls, values, "detector settings")
