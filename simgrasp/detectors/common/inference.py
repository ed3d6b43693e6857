"""The half of inference every learned family shares: the device and evaluation mode, the
network input of one view, and one image detected as a batch of one.

A family's detector subclasses :class:`LearnedDetector` and implements
:meth:`~LearnedDetector.detect_batch`: network inputs to :class:`Detections` in the input
image's pixels (``rects (N, 5)``, ``scores (N,)`` descending, N >= 1: the top-1 is always
there).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Protocol, TypeVar

import numpy as np
import torch

from simgrasp.detectors.common.input import centre_crop
from simgrasp.grasp.rectangle import Detections


class DetectorSettings(Protocol):
    """What inference reads of a family's settings."""

    @property
    def input_mode(self) -> str: ...

    @property
    def input_size_px(self) -> int: ...


def default_device() -> torch.device:
    return torch.device("cuda" if torch.cuda.is_available() else "cpu")


def top1_and_above(scores: np.ndarray, score_threshold: float) -> np.ndarray:
    """Mask of the scores ``(N,)`` (descending) at least ``score_threshold``, and always the
    first: a detector reports its top-1 whatever its score."""
    keep = scores >= score_threshold
    keep[0] = True
    return keep


DetectorT = TypeVar("DetectorT", bound="LearnedDetector")


class LearnedDetector:
    """A trained network of any family with its decoding: ``detector.detect(rgb, depth_m)``.

    A family implements :meth:`network_from_file` and :meth:`detect_batch`.
    """

    def __init__(self, model: torch.nn.Module, device: torch.device | str | None = None) -> None:
        self.device = torch.device(device) if device is not None else default_device()
        # Process-wide: denormal floats (common in the outputs of untrained or lightly
        # trained layers) slow CPU convolutions up to ~10x; flushing them to 0 costs nothing.
        torch.set_flush_denormal(True)
        self.model = model.to(self.device).eval()
        self.settings: DetectorSettings = model.config  # type: ignore[assignment]

    @staticmethod
    def network_from_file(path: Path) -> torch.nn.Module:
        """The family's network stored in the checkpoint at ``path``; a
        :class:`~simgrasp.detectors.common.checkpoint_file.CheckpointError` if unusable."""
        raise NotImplementedError

    @classmethod
    def from_checkpoint(
        cls: type[DetectorT], path: Path | str, device: torch.device | str | None = None
    ) -> DetectorT:
        """The detector of the checkpoint at ``path``, with the family's default decoding."""
        return cls(cls.network_from_file(Path(path)), device)

    @property
    def input_mode(self) -> str:
        """Which of the images :meth:`detect` reads (``"rgb"``, ``"rgd"``, ``"depth"``)."""
        return self.settings.input_mode

    def detect(
        self, rgb: np.ndarray, depth_m: np.ndarray | None, score_threshold: float = 0.5
    ) -> Detections:
        """Grasps in one image.

        Args:
            rgb: ``(H, W, 3) uint8``.
            depth_m: ``(H, W) float32`` [m], NaN for holes (unused by RGB models).
            score_threshold: the score a grasp needs beyond the top-1, which is always
                returned.
        """
        return self.detect_batch([rgb], [depth_m], score_threshold)[0]

    def __call__(
        self, rgb: np.ndarray, depth_m: np.ndarray | None, score_threshold: float = 0.5
    ) -> Detections:
        return self.detect(rgb, depth_m, score_threshold)

    def detect_batch(
        self,
        rgbs: Sequence[np.ndarray],
        depths_m: Sequence[np.ndarray | None],
        score_threshold: float = 0.5,
    ) -> list[Detections]:
        """:meth:`detect` for many images in one forward pass."""
        raise NotImplementedError

    def centre_crops(self, images: Sequence[np.ndarray]) -> tuple[np.ndarray, list[np.ndarray]]:
        """Network inputs ``(B, S, S, C)`` centre-cropped to the input size S and each crop's
        offset ``(x, y)`` [px] in its image (add it to a rectangle to return to the image)."""
        crops, offsets = zip(
            *(centre_crop(im, self.settings.input_size_px) for im in images), strict=True
        )
        return np.stack(crops), list(offsets)
