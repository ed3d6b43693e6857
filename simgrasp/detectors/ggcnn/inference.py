"""Run a trained GG-CNN on camera images: its maps -> grasp rectangles.

Decoding (GG-CNN's post-processing, :func:`grasps_from_maps`):

1. Blur Q with a Gaussian of ``quality_sigma_px`` (2 px, GG-CNN's), the ``cos 2θ`` and
   ``sin 2θ`` maps with ``angle_sigma_px`` (2 px; GG-CNN blurs the angle itself, which mixes
   angles across the ±90° wrap, so the two components are blurred instead) and the width
   with ``width_sigma_px`` (1 px).
2. Peaks: pixels that equal the maximum of Q in their ``(2 d + 1)``-pixel square
   (``d = min_distance_px``, 10) and have Q >= ``min_quality`` (0.1), best first, each more
   than ``d`` pixels (Chebyshev) from every better one kept, at most ``max_grasps`` (10).
   The global maximum of Q is always the first peak, whatever its value.
3. Each peak ``(row i, col j)`` is the rectangle ``x = j, y = i``, ``w = W * width_scale_px``
   (clipped to ``[MIN_WIDTH_PX, width_scale_px]``: a rectangle of no area has no pixels to
   lift a grasp from, and no defined Jaccard index), ``θ = ½ atan2(sin 2θ, cos 2θ)`` in
   degrees (wrapped by :func:`~simgrasp.grasp.rectangle.wrap_angle_deg`), score = Q clipped
   to ``[0, 1]``.

   **h convention**: GG-CNN predicts no plate size; like GG-CNN's evaluation code
   (``g.width = g.length / 2``), ``h = plate_ratio * w`` with ``plate_ratio = 0.5``.

   The angle needs no sign change: the targets encode this project's θ (counter-clockwise as
   a viewer sees the image, ``θ = -atan2(dy, dx)`` with image y down), which is also GG-CNN's
   (its ``arctan2(-dy, dx)``).

Invariant: decoding the target maps of :func:`.targets.grasp_maps` gives back
their rectangles (see that module; tested as a round trip).

Images are centre-cropped (zero-padded where smaller) to ``input_size_px`` at their native
scale, as the detector's are (:func:`simgrasp.detectors.common.input.centre_crop`), and the
rectangles shifted back into the input image's pixels. :meth:`GGCNNDetector.detect_batch`
has the detector's interface, so :func:`simgrasp.detectors.common.evaluation.evaluate` and the
policy loop use either family alike.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from scipy.ndimage import gaussian_filter, maximum_filter

from simgrasp.detectors.common.inference import LearnedDetector, top1_and_above
from simgrasp.detectors.common.input import make_detector_input
from simgrasp.detectors.ggcnn.checkpoint import ggcnn_from_checkpoint, load_ggcnn_file
from simgrasp.detectors.ggcnn.model import GGCNN, GGCNNConfig, images_to_tensor
from simgrasp.grasp.rectangle import Detections, wrap_angle_deg

#: The narrowest jaw opening [px] a decoded rectangle gets.
MIN_WIDTH_PX = 1.0


@dataclass(frozen=True)
class PeakConfig:
    """GG-CNN's map decoding (see the module docstring); lengths in pixels."""

    quality_sigma_px: float = 2.0
    angle_sigma_px: float = 2.0
    width_sigma_px: float = 1.0
    min_distance_px: int = 10
    min_quality: float = 0.1
    max_grasps: int = 10
    plate_ratio: float = 0.5


def quality_peaks(
    quality: np.ndarray, min_distance_px: int, min_quality: float, max_peaks: int
) -> np.ndarray:
    """``(K, 2) int`` ``(row, col)`` of the peaks of ``quality (H, W)``, best first (step 2
    of the module docstring); ``K >= 1``: the global maximum is always there."""
    size = 2 * min_distance_px + 1
    is_peak = (quality == maximum_filter(quality, size=size, mode="nearest")) & (
        quality >= min_quality
    )
    is_peak.flat[np.argmax(quality)] = True
    rows, cols = np.nonzero(is_peak)
    order = np.argsort(-quality[rows, cols], kind="stable")  # ties: row-major order
    rows, cols = rows[order], cols[order]
    alive = np.ones(len(rows), dtype=bool)
    kept: list[int] = []
    while alive.any() and len(kept) < max_peaks:
        best = int(np.argmax(alive))  # the first (best) candidate still alive
        kept.append(best)
        alive &= np.maximum(np.abs(rows - rows[best]), np.abs(cols - cols[best])) > min_distance_px
    return np.column_stack([rows[kept], cols[kept]])


def grasps_from_maps(
    maps: np.ndarray, width_scale_px: float, config: PeakConfig = PeakConfig()
) -> Detections:
    """Rectangles ``(K, 5)`` and scores of maps ``(4, H, W)`` (Q, cos 2θ, sin 2θ, W) in the
    maps' pixels, best first; at least one (the global maximum of Q)."""
    maps = np.asarray(maps, dtype=np.float64)
    quality = gaussian_filter(maps[0], config.quality_sigma_px)
    cos2 = gaussian_filter(maps[1], config.angle_sigma_px)
    sin2 = gaussian_filter(maps[2], config.angle_sigma_px)
    width = gaussian_filter(maps[3], config.width_sigma_px)
    peaks = quality_peaks(quality, config.min_distance_px, config.min_quality, config.max_grasps)
    rows, cols = peaks[:, 0], peaks[:, 1]
    w = np.clip(width[rows, cols] * width_scale_px, MIN_WIDTH_PX, width_scale_px)
    theta = wrap_angle_deg(np.degrees(0.5 * np.arctan2(sin2[rows, cols], cos2[rows, cols])))
    rects = np.column_stack([cols, rows, w, config.plate_ratio * w, np.atleast_1d(theta)])
    return Detections(rects, np.clip(quality[rows, cols], 0.0, 1.0))


class GGCNNDetector(LearnedDetector):
    """A trained GG-CNN with its decoding: ``detector.detect(rgb, depth_m)``."""

    def __init__(
        self,
        model: GGCNN,
        device: torch.device | str | None = None,
        peaks: PeakConfig = PeakConfig(),
    ) -> None:
        super().__init__(model, device)
        self.config: GGCNNConfig = model.config
        self.peaks = peaks

    @staticmethod
    def network_from_file(path: Path) -> torch.nn.Module:
        return ggcnn_from_checkpoint(load_ggcnn_file(path), path)

    def detect_batch(
        self,
        rgbs: Sequence[np.ndarray],
        depths_m: Sequence[np.ndarray | None],
        score_threshold: float = 0.5,
    ) -> list[Detections]:
        """:meth:`detect` for many images in one forward pass."""
        crops, offsets = self.centre_crops(
            [
                make_detector_input(c, d, self.config.detector_input_mode)
                for c, d in zip(rgbs, depths_m, strict=True)
            ]
        )
        maps = self.maps(self.config.select_channels(crops))
        results = []
        for image_maps, offset in zip(maps, offsets, strict=True):
            found = grasps_from_maps(image_maps, self.config.width_scale_px, self.peaks)
            found = found[top1_and_above(found.scores, score_threshold)]
            results.append(Detections(found.rects + np.array([*offset, 0, 0, 0]), found.scores))
        return results

    def maps(self, inputs: np.ndarray) -> np.ndarray:
        """The raw maps ``(B, 4, H, W) float32`` of network inputs ``(B, H, W, C) uint8``."""
        with torch.inference_mode():
            return self.model(images_to_tensor(inputs, self.device)).float().cpu().numpy()
