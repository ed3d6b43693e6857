"""One file per trained GG-CNN: weights, the settings to rebuild it, training metadata.

Format (``torch.save`` of a dict of plain types and tensors, read back with
:func:`simgrasp.detector.safe_load.load_tensors`, ``weights_only``, so loading runs no
pickled code)::

    {"format": "simgrasp-ggcnn", "version": 1,
     "config": GGCNNConfig.to_dict(), "model": state_dict,
     "metadata": {...JSON-able: training settings, epoch, step, data, train image ids...},
     "training_state": None or {"optimizer": ..., "epoch": ..., "step": ...}}

The ``format`` field is the checkpoint's model type: ``simgrasp.make_policy(PATH)`` hands a
file storing ``simgrasp-ggcnn`` to :func:`simgrasp.ggcnn.policy.load_ggcnn_checkpoint`
(registered through the ``simgrasp.checkpoint_formats`` entry point). Files are written
atomically (temporary file + rename).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from simgrasp.detector.checkpoint import (
    CheckpointError,
    read_checkpoint_file,
    write_checkpoint_file,
)
from simgrasp.errors import UserError
from simgrasp.ggcnn.model import GGCNN, GGCNNConfig

#: The model type stored in the ``format`` field.
GGCNN_FORMAT = "simgrasp-ggcnn"
VERSION = 1
#: How a user makes a checkpoint, for the messages.
_TRAIN_COMMAND = "python -m simgrasp.ggcnn train"


@dataclass(frozen=True)
class GGCNNCheckpoint:
    """The content of a checkpoint file (see the module docstring)."""

    config: GGCNNConfig
    model_state: dict
    metadata: dict = field(default_factory=dict)
    training_state: dict | None = None


def save_ggcnn_checkpoint(path: Path, checkpoint: GGCNNCheckpoint) -> None:
    """Write ``checkpoint`` to ``path`` atomically, creating parent folders."""
    write_checkpoint_file(
        path, GGCNN_FORMAT, VERSION, checkpoint.config.to_dict(), checkpoint.model_state,
        checkpoint.metadata, checkpoint.training_state,
    )  # fmt: skip


def load_ggcnn_file(path: Path) -> GGCNNCheckpoint:
    """Read a checkpoint; :class:`CheckpointError` says what is wrong with a bad file."""
    path = Path(path)
    payload = read_checkpoint_file(path, GGCNN_FORMAT, VERSION, _TRAIN_COMMAND)
    try:
        config = GGCNNConfig.from_dict(payload["config"])
        return GGCNNCheckpoint(
            config, payload["model"], payload["metadata"], payload["training_state"]
        )
    except (KeyError, TypeError, UserError) as error:
        raise CheckpointError(f"{path} is incompatible with this simgrasp: {error}") from error


def ggcnn_from_checkpoint(checkpoint: GGCNNCheckpoint, source: Path | str = "checkpoint") -> GGCNN:
    """Rebuild the network of ``checkpoint`` and load its weights (CPU, eval mode)."""
    model = GGCNN(checkpoint.config)
    try:
        model.load_state_dict(checkpoint.model_state)
    except (RuntimeError, TypeError, AttributeError) as error:
        raise CheckpointError(
            f"{source}: weights do not fit a GG-CNN with {checkpoint.config.channels} "
            f"input channel(s): {error}"
        ) from error
    return model.eval()
