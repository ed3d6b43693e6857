"""The fully convolutional grasp network: backbone + the paper's two 3x3 conv heads."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from torch import nn

from simgrasp.detectors.oriented_anchor.backbones import BACKBONES, build_backbone
from simgrasp.detectors.oriented_anchor.config import DetectorConfig


class GraspNet(nn.Module):
    """Maps images to per-anchor class logits and offsets.

    ``forward(images (B, 3, H, W) float on the 0..255 scale)`` returns
    ``cls_logits (B, A, 2)`` (index 1 = graspable) and ``offsets (B, A, 5)`` with
    ``A = rows * cols * k`` in the anchor order of
    :mod:`simgrasp.detectors.oriented_anchor.anchors`. The
    input normalisation of the config is applied inside.
    """

    # Buffers registered in __init__; declared so that they are typed as tensors (nn.Module
    # types the attributes it looks up as ``Tensor | Module``).
    pixel_mean: torch.Tensor
    pixel_std: torch.Tensor

    def __init__(self, config: DetectorConfig, pretrained: Path | None = None) -> None:
        super().__init__()
        self.config = config
        channels = BACKBONES[config.backbone].channels[config.feature]
        self.backbone = build_backbone(config.backbone, config.feature, pretrained)
        self.classifier = nn.Conv2d(channels, 2 * config.k, kernel_size=3, padding=1)
        self.regressor = nn.Conv2d(channels, 5 * config.k, kernel_size=3, padding=1)
        for head in (self.classifier, self.regressor):
            nn.init.normal_(head.weight, std=0.01)
            assert head.bias is not None  # nn.Conv2d's default bias=True
            nn.init.zeros_(head.bias)
        self.register_buffer("pixel_mean", torch.tensor(config.pixel_mean).view(1, 3, 1, 1))
        self.register_buffer("pixel_std", torch.tensor(config.pixel_std).view(1, 3, 1, 1))

    def forward(self, images: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        grid = self.config.anchor_grid((images.shape[-2], images.shape[-1]))
        features = self.backbone((images - self.pixel_mean) / self.pixel_std)
        if tuple(features.shape[-2:]) != grid.grid_hw:
            raise ValueError(
                f"feature map {tuple(features.shape[-2:])} != anchor grid {grid.grid_hw}"
            )
        batch = images.shape[0]
        # (B, k*c, H, W) -> (B, H, W, k, c) -> (B, H*W*k, c): angle varies fastest.
        cls_logits = self.classifier(features).permute(0, 2, 3, 1).reshape(batch, -1, 2)
        offsets = self.regressor(features).permute(0, 2, 3, 1).reshape(batch, -1, 5)
        return cls_logits, offsets


def images_to_tensor(
    images: torch.Tensor | np.ndarray | list, device: torch.device
) -> torch.Tensor:
    """``(B, H, W, 3) uint8`` detector inputs (numpy or torch) -> ``(B, 3, H, W) float32``."""
    batch = torch.as_tensor(images).to(device)
    return batch.permute(0, 3, 1, 2).float()
