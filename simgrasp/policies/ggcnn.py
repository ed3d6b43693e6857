"""A trained GG-CNN as a simgrasp policy, entering the way an outside package's would.

``pyproject.toml`` registers two entry points, read by :mod:`simgrasp.policies.registry`:

- ``simgrasp.policies``: ``ggcnn = simgrasp.policies.ggcnn:make_policy``, so ``--policy ggcnn``
  runs the shipped ``policies/ggcnn.pt`` and ``--policy ggcnn:PATH`` another file;
- ``simgrasp.checkpoint_formats``: ``simgrasp-ggcnn = ...:load_ggcnn_checkpoint``, so
  ``--policy PATH`` runs any checkpoint storing that model type, whatever its suffix.

The policy returns every peak with Q of at least the paper's 0.5 (at most 10, each more than
10 px from a better one) and always the top-1; the trial's selection rule then picks the
rectangle to execute, as it does for the oriented-anchor detector.
"""

from __future__ import annotations

from pathlib import Path

from simgrasp.detectors.ggcnn.checkpoint import GGCNN_FORMAT
from simgrasp.errors import UserError
from simgrasp.policies.learned import LearnedPolicy
from simgrasp.resources import shipped_dir

#: The GG-CNN checkpoint simgrasp ships (``--policy ggcnn``).
SHIPPED_CHECKPOINT_NAME = "ggcnn.pt"


def load_ggcnn_checkpoint(path: Path) -> LearnedPolicy:
    """The loader of checkpoints whose model type is ``simgrasp-ggcnn``."""
    from simgrasp.detectors.ggcnn.inference import GGCNNDetector  # torch, on first use

    return LearnedPolicy.from_checkpoint(path, lambda p: GGCNNDetector.from_checkpoint(p, "cpu"))


def make_policy(arg: str | None) -> LearnedPolicy:
    """``--policy ggcnn[:PATH]``: the GG-CNN at ``PATH``, by default the shipped one."""
    path = Path(arg).expanduser() if arg else shipped_dir("policies") / SHIPPED_CHECKPOINT_NAME
    if not path.is_file():
        raise UserError(
            f"policy ggcnn: no checkpoint at {path}; give ggcnn:PATH to a {GGCNN_FORMAT} "
            "checkpoint (simgrasp ggcnn train writes one)"
        )
    return load_ggcnn_checkpoint(path)
