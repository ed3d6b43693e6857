"""A trained GG-CNN as a simgrasp policy, entering the way an outside package's would.

``pyproject.toml`` registers two entry points, read by :mod:`simgrasp.policies.registry`:

- ``simgrasp.policies``: ``ggcnn = simgrasp.ggcnn.policy:make_policy``, so ``--policy
  ggcnn`` runs the shipped ``policies/ggcnn.pt`` and ``--policy ggcnn:PATH`` another file;
- ``simgrasp.checkpoint_formats``: ``simgrasp-ggcnn = ...:load_ggcnn_checkpoint``, so
  ``--policy PATH`` runs any checkpoint storing that model type, whatever its suffix.

The policy returns every peak with Q of at least the paper's 0.5 (at most 10, each more than
10 px from a better one) and always the top-1; the trial's selection rule then picks the
rectangle to execute, as it does for the oriented-anchor detector.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from simgrasp.errors import UserError
from simgrasp.ggcnn.checkpoint import GGCNN_FORMAT
from simgrasp.ggcnn.inference import GGCNNDetector
from simgrasp.grasp.rectangle import Detections
from simgrasp.policies.base import View
from simgrasp.policies.learned import DETECTOR_THREADS
from simgrasp.resources import shipped_dir

#: The GG-CNN checkpoint simgrasp ships (``--policy ggcnn``).
SHIPPED_CHECKPOINT_NAME = "ggcnn.pt"


class GGCNNPolicy:
    """Runs a :class:`~simgrasp.ggcnn.inference.GGCNNDetector` on the head camera's view."""

    def __init__(self, detector: GGCNNDetector, name: str = "ggcnn") -> None:
        self.detector = detector
        self.name = name

    @classmethod
    def from_checkpoint(cls, path: Path, threads: int = DETECTOR_THREADS) -> GGCNNPolicy:
        """The GG-CNN stored at ``path``, named after its file stem, with torch pinned to
        ``threads`` CPU threads (process-wide; why: :data:`simgrasp.policies.learned.
        DETECTOR_THREADS`)."""
        torch.set_num_threads(threads)
        return cls(GGCNNDetector.from_checkpoint(path, "cpu"), Path(path).stem)

    def __call__(self, view: View, rng: np.random.Generator) -> Detections:
        del rng  # deterministic
        return self.detector.detect(view.rgb, view.depth_m)


def load_ggcnn_checkpoint(path: Path) -> GGCNNPolicy:
    """The loader of checkpoints whose model type is ``simgrasp-ggcnn``."""
    return GGCNNPolicy.from_checkpoint(Path(path))


def make_policy(arg: str | None) -> GGCNNPolicy:
    """``--policy ggcnn[:PATH]``: the GG-CNN at ``PATH``, by default the shipped one."""
    path = Path(arg).expanduser() if arg else shipped_dir("policies") / SHIPPED_CHECKPOINT_NAME
    if not path.is_file():
        raise UserError(
            f"policy ggcnn: no checkpoint at {path}; give ggcnn:PATH to a {GGCNN_FORMAT} "
            "checkpoint (python -m simgrasp.ggcnn train writes one)"
        )
    return load_ggcnn_checkpoint(path)
