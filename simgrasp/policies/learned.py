"""A trained oriented-anchor-box detector as a policy: ``--policy PATH/TO/checkpoint.pt``
(a checkpoint whose stored model type is ``simgrasp-detector``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from simgrasp.grasp.rectangle import Detections
from simgrasp.policies.base import View
from simgrasp.policies.registry import register_checkpoint_format

#: The ``format`` field of an oriented-anchor detector checkpoint
#: (:mod:`simgrasp.detector.checkpoint`).
DETECTOR_MODEL_TYPE = "simgrasp-detector"

#: torch CPU threads of a detector in a benchmark run. The result of a convolution depends
#: on how its sums are split over threads (scores differ by ~1e-5 between 1 and 2 threads,
#: enough to change a selected rectangle now and then), so a run pins one count rather than
#: taking the machine's cores: the same machine then gives bit-identical rows whatever its
#: load or core count. One thread costs 9-24 ms per 320 x 320 image, ~2 % of a trial.
DETECTOR_THREADS = 1


class LearnedPolicy:
    """Runs a :class:`simgrasp.detector.Detector` on the head camera's RGB-D view.

    Returns every detection above the paper's 0.5 score (after rotated NMS), and always the
    top-1; the trial's selection rule then picks the rectangle to execute.
    """

    def __init__(self, detector, name: str = "detector") -> None:
        self.detector = detector
        self.name = name

    @classmethod
    def from_checkpoint(cls, path: Path, threads: int = DETECTOR_THREADS) -> LearnedPolicy:
        """The detector stored at ``path``, with torch pinned to ``threads`` CPU threads
        (process-wide: see :data:`DETECTOR_THREADS`)."""
        import torch  # imported only for learned policies

        from simgrasp.detector import Detector

        torch.set_num_threads(threads)
        return cls(Detector.from_checkpoint(path), Path(path).stem)

    def __call__(self, view: View, rng: np.random.Generator) -> Detections:
        del rng
        return self.detector.detect(view.rgb, view.depth_m)


@register_checkpoint_format(DETECTOR_MODEL_TYPE)
def load_detector_policy(path: Path) -> LearnedPolicy:
    return LearnedPolicy.from_checkpoint(path)
