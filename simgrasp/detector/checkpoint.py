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

import os
from dataclasses import dataclass, field
from pathlib import Path

import torch

from simgrasp.detector.config import DetectorConfig
from simgrasp.detector.model import GraspNet
from simgrasp.detector.safe_load import UnsafeFileError, load_tensors
from simgrasp.errors import UserError

FORMAT = "simgrasp-detector"
VERSION = 1


class CheckpointError(UserError):
    """A checkpoint file that is missing, corrupted, truncated or incompatible."""


@dataclass(frozen=True)
class Checkpoint:
    """The content of a checkpoint file (see the module docstring)."""

    config: DetectorConfig
    model_state: dict
    metadata: dict = field(default_factory=dict)
    training_state: dict | None = None


def write_checkpoint_file(
    path: Path, model_type: str, version: int, config: dict, model_state: dict,
    metadata: dict, training_state: dict | None,
) -> None:  # fmt: skip
    """Write a checkpoint of any model family to ``path`` atomically (temporary file +
    rename), creating parent folders; ``model_type`` goes into its ``format`` field."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = {
        "format": model_type,
        "version": version,
        "config": config,
        "model": model_state,
        "metadata": metadata,
        "training_state": training_state,
    }
    temporary = path.with_name(path.name + ".tmp")
    torch.save(payload, temporary)
    os.replace(temporary, path)


def read_checkpoint_payload(path: Path, train_command: str) -> object:
    """The unpickled content of a checkpoint file (tensors and plain containers only); a
    :class:`CheckpointError` for a missing, unsafe or damaged file (``train_command``: how to
    make one)."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"no checkpoint file at {path}; train one with `{train_command}`")
    try:
        return load_tensors(path)
    except UnsafeFileError as error:
        raise CheckpointError(f"{error}; use a checkpoint written by `{train_command}`") from None
    except Exception as error:  # torch raises many types for damaged zips and pickles
        raise CheckpointError(
            f"{path} is corrupted or truncated and cannot be read ({type(error).__name__}); "
            "use another checkpoint or retrain"
        ) from None


def read_checkpoint_file(path: Path, model_type: str, version: int, train_command: str) -> dict:
    """The payload of a checkpoint of ``model_type`` at ``version``; a :class:`CheckpointError`
    says what is wrong with a missing, unsafe, damaged or other file (``train_command``: how
    to make one)."""
    payload = read_checkpoint_payload(path, train_command)
    found = payload.get("format") if isinstance(payload, dict) else None
    if found != model_type:
        raise CheckpointError(
            f"{path} is not a {model_type} checkpoint (its model type is {found!r}); "
            "`simgrasp.make_policy(PATH)` loads any model type"
        )
    assert isinstance(payload, dict)
    if payload.get("version") != version:
        raise CheckpointError(
            f"{path} has {model_type} checkpoint version {payload.get('version')!r}; "
            f"this simgrasp reads version {version}"
        )
    return payload


def save_checkpoint(path: Path, checkpoint: Checkpoint) -> None:
    """Write ``checkpoint`` to ``path`` atomically, creating parent folders."""
    write_checkpoint_file(
        path, FORMAT, VERSION, checkpoint.config.to_dict(), checkpoint.model_state,
        checkpoint.metadata, checkpoint.training_state,
    )  # fmt: skip


def load_checkpoint(path: Path) -> Checkpoint:
    """Read a checkpoint; :class:`CheckpointError` says what is wrong with a bad file."""
    path = Path(path)
    payload = read_checkpoint_file(path, FORMAT, VERSION, f"simgrasp train --out {path}")
    try:
        config = DetectorConfig.from_dict(payload["config"])
        return Checkpoint(config, payload["model"], payload["metadata"], payload["training_state"])
    except (KeyError, TypeError, UserError) as error:
        raise CheckpointError(f"{path} is incompatible with this simgrasp: {error}") from error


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
    model = GraspNet(checkpoint.config)
    try:
        model.load_state_dict(checkpoint.model_state)
    except (RuntimeError, TypeError, AttributeError) as error:
        raise CheckpointError(
            f"{source}: weights do not fit a {checkpoint.config.backbone} "
            f"{checkpoint.config.feature} k={checkpoint.config.k} detector: {error}"
        ) from error
    return model.eval()
