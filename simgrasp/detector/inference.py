"""Run a trained detector on camera images: top-1 and multi-grasp detections.

Images of any size are centre-cropped (zero-padded where smaller) to the network's
``input_size_px`` at their native pixel scale, as the paper tests on Cornell; the detected
rectangles are shifted back into the input image's pixel coordinates. Grasps outside the
central crop are therefore never found: frame the workspace in the middle of the image.

Results are :class:`simgrasp.grasp.Detections` (``rects (N, 5)``, ``scores (N,)`` graspable
probability, descending, N >= 1: the top-1 is always there).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import torch

from simgrasp.detector.checkpoint import load_checkpoint, model_from_checkpoint
from simgrasp.detector.config import DetectorConfig
from simgrasp.detector.input import centre_crop, make_detector_input
from simgrasp.detector.loss import GRASPABLE
from simgrasp.detector.model import GraspNet, images_to_tensor
from simgrasp.detector.nms import rotated_nms
from simgrasp.grasp.rectangle import Detections

#: Rotated IoU above which a lower-scored detection is suppressed.
NMS_IOU = 0.5
#: Highest-scored anchors decoded before NMS.
PRE_NMS_TOP_N = 100


def default_device() -> torch.device:
    return torch.device("cuda" if torch.cuda.is_available() else "cpu")


class Detector:
    """A trained grasp network with its decoding: ``detector.detect(rgb, depth_m)``."""

    def __init__(
        self,
        model: GraspNet,
        device: torch.device | str | None = None,
        nms_iou: float = NMS_IOU,
        pre_nms_top_n: int = PRE_NMS_TOP_N,
    ) -> None:
        self.device = torch.device(device) if device is not None else default_device()
        # Process-wide: denormal floats (common in the outputs of untrained or lightly
        # trained layers) slow CPU convolutions up to ~10x; flushing them to 0 costs nothing.
        torch.set_flush_denormal(True)
        self.model = model.to(self.device).eval()
        self.config: DetectorConfig = model.config
        self.nms_iou = nms_iou
        self.pre_nms_top_n = pre_nms_top_n
        size = self.config.input_size_px
        grid = self.config.anchor_grid((size, size))
        self._anchors = grid.rects()  # (A, 5)
        self._coder = self.config.coder()

    @classmethod
    def from_checkpoint(
        cls, path: Path | str, device: torch.device | str | None = None
    ) -> Detector:
        """Load a checkpoint written by training; :class:`CheckpointError` if it is unusable."""
        return cls(model_from_checkpoint(load_checkpoint(Path(path)), path), device)

    @property
    def input_mode(self) -> str:
        """``"rgb"`` or ``"rgd"``: whether :meth:`detect` reads ``depth_m``."""
        return self.config.input_mode

    def detect(
        self, rgb: np.ndarray, depth_m: np.ndarray | None, score_threshold: float = 0.5
    ) -> Detections:
        """Grasps in one image.

        Args:
            rgb: ``(H, W, 3) uint8``.
            depth_m: ``(H, W) float32`` [m], NaN for holes (unused for RGB models).
            score_threshold: graspable probability a grasp needs beyond the top-1, which is
                always returned.
        """
        return self.detect_batch([rgb], [depth_m], score_threshold)[0]

    __call__ = detect

    def detect_batch(
        self,
        rgbs: Sequence[np.ndarray],
        depths_m: Sequence[np.ndarray | None],
        score_threshold: float = 0.5,
    ) -> list[Detections]:
        """:meth:`detect` for many images in one forward pass."""
        inputs = [
            make_detector_input(c, d, self.input_mode) for c, d in zip(rgbs, depths_m, strict=True)
        ]
        return self.detect_inputs(inputs, score_threshold)

    def detect_inputs(
        self, images: Sequence[np.ndarray], score_threshold: float = 0.5
    ) -> list[Detections]:
        """Detections for ready detector inputs ``(H, W, 3) uint8`` (see :mod:`.input`)."""
        crops, offsets = zip(
            *(centre_crop(im, self.config.input_size_px) for im in images), strict=True
        )
        with torch.inference_mode():
            cls_logits, offsets_pred = self.model(images_to_tensor(np.stack(crops), self.device))
            scores = torch.softmax(cls_logits, dim=-1)[..., GRASPABLE]
            top = min(self.pre_nms_top_n, scores.shape[1])
            top_scores, top_index = scores.topk(top, dim=1)
            top_offsets = torch.gather(offsets_pred, 1, top_index[..., None].expand(-1, -1, 5))
        top_scores_np = top_scores.double().cpu().numpy()
        top_index_np = top_index.cpu().numpy()
        top_offsets_np = top_offsets.double().cpu().numpy()
        return [
            self._decode(
                top_scores_np[i], top_index_np[i], top_offsets_np[i], offsets[i], score_threshold
            )
            for i in range(len(images))
        ]

    def _decode(
        self,
        scores: np.ndarray,
        anchor_index: np.ndarray,
        offsets: np.ndarray,
        crop_offset_xy: np.ndarray,
        score_threshold: float,
    ) -> Detections:
        """Decode one image's candidates (sorted by score), NMS, shift to input pixels."""
        keep = scores >= score_threshold
        keep[0] = True  # the top-1 is always reported
        rects = self._coder.decode(offsets[keep], self._anchors[anchor_index[keep]])
        order = rotated_nms(rects, scores[keep], self.nms_iou)
        rects = rects[order]
        rects[:, :2] += crop_offset_xy
        return Detections(rects, scores[keep][order])
