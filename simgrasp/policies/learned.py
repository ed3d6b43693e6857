"""A trained oriented-anchor-box detector as a policy: ``--policy PATH/TO/checkpoint.pt``."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from simgrasp.grasp import Detections
from simgrasp.policies.base import View


class LearnedPolicy:
    """Runs a :class:`simgrasp.detector.Detector` on the head camera's RGB-D view.

    Returns every detection above the paper's 0.5 score (after rotated NMS), and always the
    top-1; the trial's selection rule then picks the rectangle to execute.
    """

    def __init__(self, detector) -> None:
        self.detector = detector

    @classmethod
    def from_checkpoint(cls, path: Path) -> LearnedPolicy:
        from simgrasp.detector import Detector  # torch is imported only for learned policies

        return cls(Detector.from_checkpoint(path))

    def __call__(self, view: View, rng: np.random.Generator) -> Detections:
        del rng
        return self.detector.detect(view.rgb, view.depth_m)
