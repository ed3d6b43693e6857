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

from simgrasp.detectors.common.inference import LearnedDetector, top1_and_above
from simgrasp.detectors.common.input import make_detector_input
from simgrasp.detectors.oriented_anchor.checkpoint import load_checkpoint, model_from_checkpoint
from simgrasp.detectors.oriented_anchor.config import DetectorConfig
from simgrasp.detectors.oriented_anchor.loss import GRASPABLE
from simgrasp.detectors.oriented_anchor.model import GraspNet, images_to_tensor
from simgrasp.detectors.oriented_anchor.nms import rotated_nms
from simgrasp.grasp.rectangle import Detections

#: Rotated IoU above which a lower-scored detection is suppressed.
NMS_IOU = 0.5
#: Highest-scored anchors decoded before NMS.
PRE_NMS_TOP_N = 100


class Detector(LearnedDetector):
    """A trained grasp network with its decoding: ``detector.detect(rgb, depth_m)``."""

    def __init__(
        self,
        model: GraspNet,
        device: torch.device | str | None = None,
        nms_iou: float = NMS_IOU,
        pre_nms_top_n: int = PRE_NMS_TOP_N,
    ) -> None:
        super().__init__(model, device)
        self.config: DetectorConfig = model.config
        self.nms_iou = nms_iou
        self.pre_nms_top_n = pre_nms_top_n
        size = self.config.input_size_px
        grid = self.config.anchor_grid((size, size))
        self._anchors = grid.rects()  # (A, 5)
        self._coder = self.config.coder()

    @staticmethod
    def network_from_file(path: Path) -> torch.nn.Module:
        return model_from_checkpoint(load_checkpoint(path), path)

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
        crops, offsets = self.centre_crops(images)
        with torch.inference_mode():
            cls_logits, offsets_pred = self.model(images_to_tensor(crops, self.device))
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
        keep = top1_and_above(scores, score_threshold)
        rects = self._coder.decode(offsets[keep], self._anchors[anchor_index[keep]])
        order = rotated_nms(rects, scores[keep], self.nms_iou)
        rects = rects[order]
        rects[:, :2] += crop_offset_xy
        return Detections(rects, scores[keep][order])
