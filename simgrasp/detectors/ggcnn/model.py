"""The GG-CNN network (Morrison, Corke, Leitner 2018) and the settings it is built from.

Architecture (the paper's Fig. 3 and its code), ReLU after every layer but the heads::

    Conv(9x9, 32, stride 3) - Conv(5x5, 16, stride 2) - Conv(3x3, 8, stride 2)
    - ConvT(3x3, 8, stride 2) - ConvT(5x5, 16, stride 2) - ConvT(9x9, 32, stride 3)
    - four 2x2 conv heads: Q, cos 2θ, sin 2θ, W

62,420 parameters with the 1-channel depth input (67,604 with 3 channels). The paddings are
GG-CNN's (3, 2, 1; transposed 1, 2, 3 with output padding 1), which map an input whose side
is a multiple of 12 to maps of exactly its size; other inputs are padded at the bottom and
right (edge values repeated) to the next multiple of 12 and the maps cropped back, so map
pixel ``(i, j)`` always belongs to input pixel ``(i, j)``. The heads are linear (no
sigmoid, as in GG-CNN's code); inference clips Q to ``[0, 1]``.

Input (:data:`GGCNN_INPUT_MODES`): ``"depth"`` (default, GG-CNN proper, 1 channel) is the
depth image normalised per image to 0..255 by
:func:`simgrasp.detectors.common.input.normalise_depth` — exactly the blue channel of the detector's
RGD input, so every mode is read from a detector input
(:func:`~simgrasp.detectors.common.input.make_detector_input`)
 by :meth:`GGCNNConfig.select_channels`;
``"rgd"`` and ``"rgb"`` keep that input's 3 channels. Inside the network each image is
scaled to ``[0, 1]`` and its per-channel mean subtracted (GG-CNN subtracts the depth
image's mean), so the offset of the depth range does not matter.

Outputs ``(B, 4, H, W)``, channels :data:`MAP_NAMES`: grasp quality Q (target ``[0, 1]``),
``cos 2θ`` and ``sin 2θ`` of the grasp angle θ (this project's convention,
:mod:`simgrasp.grasp.rectangle`), and the jaw opening ``w / width_scale_px``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from simgrasp.detectors.common.checkpoint_file import settings_from_dict, settings_to_dict
from simgrasp.detectors.common.input import INPUT_MODES
from simgrasp.errors import UserError

#: Input modes: normalised depth only (1 channel), or one of the detector's 3-channel modes.
GGCNN_INPUT_MODES = ("depth", *INPUT_MODES)
#: The output maps, in channel order.
MAP_NAMES = ("quality", "cos", "sin", "width")
#: The side of an input that maps to outputs of exactly its size (the network's stride).
SIZE_MULTIPLE_PX = 12

#: GG-CNN's layers: (out channels, kernel, stride, padding) of the encoder, then the decoder.
_ENCODER = ((32, 9, 3, 3), (16, 5, 2, 2), (8, 3, 2, 1))
_DECODER = ((8, 3, 2, 1), (16, 5, 2, 2), (32, 9, 3, 3))


@dataclass(frozen=True)
class GGCNNConfig:
    """Every setting needed to rebuild a GG-CNN and read its maps; stored in checkpoints.

    Attributes:
        input_mode: one of :data:`GGCNN_INPUT_MODES`.
        input_size_px: side of the square network input; other images are centre-cropped
            (:func:`simgrasp.detectors.common.input.centre_crop`), as the detector's are.
        width_scale_px: jaw opening [px] that the width map's 1.0 stands for (GG-CNN: 150).
    """

    input_mode: str = "depth"
    input_size_px: int = 320
    width_scale_px: float = 150.0

    def __post_init__(self) -> None:
        if self.input_mode not in GGCNN_INPUT_MODES:
            raise UserError(
                f"unknown GG-CNN input mode {self.input_mode!r}; "
                f"valid modes: {', '.join(GGCNN_INPUT_MODES)}"
            )
        if self.input_size_px < SIZE_MULTIPLE_PX or not self.width_scale_px > 0:
            raise UserError(
                f"GG-CNN needs input_size_px >= {SIZE_MULTIPLE_PX} and width_scale_px > 0, "
                f"got {self.input_size_px} and {self.width_scale_px}"
            )

    @property
    def detector_input_mode(self) -> str:
        """The detector input mode the network input is read from (depth: RGD's blue)."""
        return "rgd" if self.input_mode == "depth" else self.input_mode

    @property
    def channels(self) -> int:
        return 1 if self.input_mode == "depth" else 3

    def select_channels(self, detector_inputs: np.ndarray) -> np.ndarray:
        """``(..., H, W, 3) uint8`` detector inputs -> ``(..., H, W, channels) uint8``."""
        if self.input_mode == "depth":
            return detector_inputs[..., 2:3]
        return detector_inputs

    def to_dict(self) -> dict:
        return settings_to_dict(self)

    @classmethod
    def from_dict(cls, values: dict) -> GGCNNConfig:
        """Inverse of :meth:`to_dict`; unknown keys raise :class:`UserError`."""
        return settings_from_dict(cls, values, "GG-CNN settings")


class GGCNN(nn.Module):
    """``forward(images (B, C, H, W) float on the 0..255 scale) -> maps (B, 4, H, W)``."""

    def __init__(self, config: GGCNNConfig) -> None:
        super().__init__()
        self.config = config
        layers: list[nn.Module] = []
        channels = config.channels
        for out, kernel, stride, padding in _ENCODER:
            layers += [nn.Conv2d(channels, out, kernel, stride, padding), nn.ReLU()]
            channels = out
        for out, kernel, stride, padding in _DECODER:
            layers += [
                nn.ConvTranspose2d(channels, out, kernel, stride, padding, output_padding=1),
                nn.ReLU(),
            ]
            channels = out
        self.features = nn.Sequential(*layers)
        self.heads = nn.Conv2d(channels, len(MAP_NAMES), kernel_size=2)  # the four 2x2 heads
        for module in self.modules():  # GG-CNN's initialisation
            if isinstance(module, (nn.Conv2d, nn.ConvTranspose2d)):
                nn.init.xavier_uniform_(module.weight)
        # Channels-last tensors take oneDNN's convolutions on CPU: training runs ~1.4x (one
        # thread) to ~2.4x (two threads) faster than in the default layout (measured).
        self.to(memory_format=torch.channels_last)

    def forward(self, images: torch.Tensor) -> torch.Tensor:
        height, width = images.shape[-2:]
        x = images / 255.0
        x = x - x.mean(dim=(-2, -1), keepdim=True)
        pad_h, pad_w = (-height) % SIZE_MULTIPLE_PX, (-width) % SIZE_MULTIPLE_PX
        if pad_h or pad_w:
            x = F.pad(x, (0, pad_w, 0, pad_h), mode="replicate")
        x = x.contiguous(memory_format=torch.channels_last)
        return self.heads(self.features(x))[..., :height, :width]


def images_to_tensor(images: np.ndarray, device: torch.device | str) -> torch.Tensor:
    """``(B, H, W, C) uint8`` network inputs -> ``(B, C, H, W) float32`` on ``device``."""
    return torch.as_tensor(np.ascontiguousarray(images)).to(device).permute(0, 3, 1, 2).float()
