"""One file per trained detector: weights, every setting to rebuild it, training metadata.

Format (``torch.save`` of a dict of plain types and tensors, read back with
``weights_only=True`` so loading runs no pickled code)::

    {"format": "simgrasp-detector", "version": 1,
     "config": DetectorConfig.to_dict(), "model": state_dict,
     "metadata": {...JSON-able: training settings, epoch, step, data...},
     "training_state": None or {"optimizer": ..., "scheduler": ..., "epoch": ..., "step": ...}}

Files are written atomically (temporary file + rename), so an interrupted save never leaves
a half-written checkpoint under the final name.
"""

from __future__ import annotations

from pathlib import Path

from simgrasp.detectors.common.checkpoint_file import (
    ModelCheckpoint,
    load_model_checkpoint,
    save_model_checkpoint,
    with_weights,
)
from simgrasp.detectors.oriented_anchor.config import DetectorConfig
from simgrasp.detectors.oriented_anchor.model import GraspNet

FORMAT = "simgrasp-detector"
VERSION = 1


#: The oriented-anchor family's checkpoint: :class:`ModelCheckpoint` of a DetectorConfig.
Checkpoint = ModelCheckpoint[DetectorConfig]


def save_checkpoint(path: Path, checkpoint: Checkpoint) -> None:
    """Write ``checkpoint`` to ``path`` atomically, creating parent folders."""
    save_model_checkpoint(path, FORMAT, VERSION, checkpoint)


def load_checkpoint(path: Path) -> Checkpoint:
    """Read a checkpoint; :class:`CheckpointError` says what is wrong with a bad file."""
    command = f"simgrasp train --out {path}"
    return load_model_checkpoint(path, FORMAT, VERSION, command, DetectorConfig.from_dict)


def shipping_copy(checkpoint: Checkpoint, half: bool = False) -> Checkpoint:
    """``checkpoint`` without its optimiser state (it can no longer be resumed, only used or
    fine-tuned with ``--init``); with ``half``, its floating-point tensors in float16 (a
    ResNet-50 C4 detector: 34 MB -> 17 MB). Loading casts them back to the model's float32;
    the metadata records ``exported: {"fp16": half}``."""
    state = {
        name: tensor.half() if half and tensor.is_floating_point() else tensor
        for name, tensor in checkpoint.model_state.items()
    }
    metadata = checkpoint.metadata | {"exported": {"fp16": bool(half)}}
    return Checkpoint(checkpoint.config, state, metadata, None)


def model_from_checkpoint(checkpoint: Checkpoint, source: Path | str = "checkpoint") -> GraspNet:
    """Rebuild the network of ``checkpoint`` and load its weights (CPU, eval mode)."""
    config = checkpoint.config
    what = f"a {config.backbone} {config.feature} k={config.k} detector"
    return with_weights(GraspNet(config), checkpoint, source, what)
