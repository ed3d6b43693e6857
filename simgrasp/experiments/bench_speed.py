"""Batch-1 detector latency, as in the paper's speed column.

End to end: building the detector input from RGB + depth, centre crop, forward pass,
softmax, top-k, decoding and NMS (:meth:`Detector.detect`). By default the top-1 grasp only
(``score_threshold=inf``), the paper's prediction; a finite threshold adds multi-grasp
decoding and NMS, whose cost grows with the number of candidates above it. Reported as the
median over ``repeats`` runs after ``warmup`` runs, with the forward pass alone beside it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import torch

from simgrasp.data.synthetic import BarScene, draw_bar
from simgrasp.detectors.oriented_anchor.inference import Detector
from simgrasp.detectors.oriented_anchor.model import images_to_tensor


@dataclass(frozen=True)
class SpeedResult:
    """Latency of one detector on one device [ms]; ``fps = 1000 / median_ms``."""

    backbone: str
    feature: str
    device: str
    image_size_px: int
    median_ms: float
    p90_ms: float
    forward_median_ms: float
    threads: int
    score_threshold: float

    @property
    def fps(self) -> float:
        return 1e3 / self.median_ms


def _median_ms(run, warmup: int, repeats: int, sync) -> np.ndarray:
    for _ in range(warmup):
        run()
    times = []
    for _ in range(repeats):
        sync()
        tic = time.perf_counter()
        run()
        sync()
        times.append(1e3 * (time.perf_counter() - tic))
    return np.asarray(times)


def benchmark_detector(
    detector: Detector,
    warmup: int = 5,
    repeats: int = 30,
    score_threshold: float = float("inf"),
    seed: int = 0,
) -> SpeedResult:
    """Time ``detector`` on a generated 320x320 RGB-D scene (plus an all-forward timing)."""
    size = detector.config.input_size_px
    rgb, depth, _ = draw_bar(np.random.default_rng(seed), BarScene(image_hw=(size, size)))
    device = detector.device

    def sync() -> None:
        if device.type == "cuda":
            torch.cuda.synchronize(device)

    end_to_end = _median_ms(
        lambda: detector.detect(rgb, depth, score_threshold), warmup, repeats, sync
    )
    batch = images_to_tensor(rgb[None], device)

    def forward() -> None:
        with torch.inference_mode():
            detector.model(batch)

    forward_ms = _median_ms(forward, warmup, repeats, sync)
    c = detector.config
    return SpeedResult(
        backbone=c.backbone,
        feature=c.feature,
        device=str(device),
        image_size_px=size,
        median_ms=float(np.median(end_to_end)),
        p90_ms=float(np.percentile(end_to_end, 90)),
        forward_median_ms=float(np.median(forward_ms)),
        threads=torch.get_num_threads(),
        score_threshold=score_threshold,
    )
