"""One file per trained GG-CNN: weights, the settings to rebuild it, training metadata.

Format (``torch.save`` of a dict of plain types and tensors, read back with
:func:`simgrasp.detectors.common.safe_load.load_tensors`, ``weights_only``, so loading runs no
pickled code)::

    {"format": "simgrasp-ggcnn", "version": 1,
     "config": GGCNNConfig.to_dict(), "model": state_dict,
     "metadata": {...JSON-able: training settings, epoch, step, data, train image ids...},
     "training_state": None or {"optimizer": ..., "epoch": ..., "step": ...}}

The ``format`` field is the checkpoint's model type: ``simgrasp.make_policy(PATH)`` hands a
file storing ``simgrasp-ggcnn`` to :func:`simgrasp.policies.ggcnn.load_ggcnn_checkpoint`
(registered through the ``simgrasp.checkpoint_formats`` entry point). Files are written
atomically (temporary file + rename).
"""

from __future__ import annotations

from pathlib import Path

from simgrasp.detectors.common.checkpoint_file import (
    ModelCheckpoint,
    load_model_checkpoint,
    save_model_checkpoint,
    with_weights,
)
from simgrasp.detectors.ggcnn.model import GGCNN, GGCNNConfig

#: The model type stored in the ``format`` field.
GGCNN_FORMAT = "simgrasp-ggcnn"
VERSION = 1
#: How a user makes a checkpoint, for the messages.
_TRAIN_COMMAND = "simgrasp ggcnn train"


#: GG-CNN's checkpoint: :class:`ModelCheckpoint` of a GGCNNConfig.
GGCNNCheckpoint = ModelCheckpoint[GGCNNConfig]


def save_ggcnn_checkpoint(path: Path, checkpoint: GGCNNCheckpoint) -> None:
    """Write ``checkpoint`` to ``path`` atomically, creating parent folders."""
    save_model_checkpoint(path, GGCNN_FORMAT, VERSION, checkpoint)


def load_ggcnn_file(path: Path) -> GGCNNCheckpoint:
    """Read a checkpoint; :class:`CheckpointError` says what is wrong with a bad file."""
    return load_model_checkpoint(path, GGCNN_FORMAT, VERSION, _TRAIN_COMMAND, GGCNNConfig.from_dict)


def ggcnn_from_checkpoint(checkpoint: GGCNNCheckpoint, source: Path | str = "checkpoint") -> GGCNN:
    """Rebuild the network of ``checkpoint`` and load its weights (CPU, eval mode)."""
    what = f"a GG-CNN with {checkpoint.config.channels} input channel(s)"
    return with_weights(GGCNN(checkpoint.config), checkpoint, source, what)
