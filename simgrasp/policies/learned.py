"""A trained detector of any learned family as a policy.

:class:`LearnedPolicy` runs a detector's ``detect(rgb, depth_m) -> Detections`` on the head
camera's view; each family adds only its checkpoint loader. The oriented-anchor detector's is
here (``--policy PATH/TO/checkpoint.pt``, a checkpoint whose stored model type is
``simgrasp-detector``); GG-CNN's enters through entry points (:mod:`simgrasp.policies.ggcnn`).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Protocol

import numpy as np

from simgrasp.grasp.rectangle import Detections
from simgrasp.policies.base import View
from simgrasp.policies.registry import register_checkpoint_format

#: The ``format`` field of an oriented-anchor detector checkpoint
#: (:mod:`simgrasp.detectors.oriented_anchor.checkpoint`).
DETECTOR_MODEL_TYPE = "simgrasp-detector"

#: torch CPU threads of a detector in a benchmark run. The result of a convolution depends
#: on how its sums are split over threads (scores differ by ~1e-5 between 1 and 2 threads,
#: enough to change a selected rectangle now and then), so a run pins one count rather than
#: taking the machine's cores: the same machine then gives bit-identical rows whatever its
#: load or core count. One thread costs 9-24 ms per 320 x 320 image, ~2 % of a trial.
DETECTOR_THREADS = 1


class RectangleDetector(Protocol):
    """What a learned family's inference offers: rectangles in image pixels of one view."""

    def detect(self, rgb: np.ndarray, depth_m: np.ndarray | None) -> Detections: ...


class LearnedPolicy:
    """Runs a learned :class:`RectangleDetector` on the head camera's RGB-D view.

    Returns every detection above the family's score threshold (the paper's 0.5), and always
    the top-1; the trial's selection rule then picks the rectangle to execute.
    """

    def __init__(self, detector: RectangleDetector, name: str = "detector") -> None:
        self.detector = detector
        self.name = name

    @classmethod
    def from_checkpoint(
        cls,
        path: Path,
        load_detector: Callable[[Path], RectangleDetector],
        threads: int = DETECTOR_THREADS,
    ) -> LearnedPolicy:
        """The detector ``load_detector(path)`` builds, named after the file's stem, with torch
        pinned to ``threads`` CPU threads (process-wide: see :data:`DETECTOR_THREADS`)."""
        import torch  # imported only for learned policies

        torch.set_num_threads(threads)
        return cls(load_detector(Path(path)), Path(path).stem)

    def __call__(self, view: View, rng: np.random.Generator) -> Detections:
        del rng  # deterministic
        return self.detector.detect(view.rgb, view.depth_m)


@register_checkpoint_format(DETECTOR_MODEL_TYPE)
def load_detector_policy(path: Path) -> LearnedPolicy:
    """The loader of checkpoints whose model type is ``simgrasp-detector``."""
    from simgrasp.detectors.oriented_anchor.inference import Detector

    return LearnedPolicy.from_checkpoint(path, Detector.from_checkpoint)
