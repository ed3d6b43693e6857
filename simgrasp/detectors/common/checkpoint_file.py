"""The checkpoint file every learned model family writes: one ``torch.save`` of plain types.

Layout (read back with ``weights_only=True``, so loading runs no pickled code)::

    {"format": <model type>, "version": <int>, "config": {...}, "model": state_dict,
     "metadata": {...JSON-able...}, "training_state": None or {...optimiser, step...}}

Files are written atomically (temporary file + rename), so an interrupted save never leaves
a half-written checkpoint under the final name. Each family (``detectors/<family>/
checkpoint.py``) names its model type and version and rebuilds its config from the dict.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any, Generic, TypeVar

import torch

from simgrasp.detectors.common.safe_load import UnsafeFileError, load_tensors
from simgrasp.errors import UserError


class CheckpointError(UserError):
    """A checkpoint file that is missing, corrupted, truncated or incompatible."""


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


#: A family's model settings: a frozen dataclass of plain values.
ConfigT = TypeVar("ConfigT")


@dataclass(frozen=True)
class ModelCheckpoint(Generic[ConfigT]):
    """The content of a checkpoint file of any family (see the module docstring).

    Attributes:
        config: the family's model settings, enough to rebuild the network.
        model_state: the network's ``state_dict``.
        metadata: JSON-able training settings, epoch, step, data.
        training_state: optimiser, scheduler, epoch and step to resume from; None in a
            shipped copy.
    """

    config: ConfigT
    model_state: dict
    metadata: dict = field(default_factory=dict)
    training_state: dict | None = None


def settings_to_dict(settings: Any) -> dict:
    """A settings dataclass as the plain dict a checkpoint stores."""
    return asdict(settings)


def settings_from_dict(cls: type[ConfigT], values: dict, what: str) -> ConfigT:
    """Inverse of :func:`settings_to_dict` for the dataclass ``cls``; unknown keys raise a
    :class:`UserError` naming ``what`` (e.g. "detector settings")."""
    known = {f.name for f in fields(cls)}  # type: ignore[arg-type]
    unknown = set(values) - known
    if unknown:
        raise UserError(f"unknown {what} {sorted(unknown)}; known: {sorted(known)}")
    return cls(**values)


def save_model_checkpoint(
    path: Path, model_type: str, version: int, checkpoint: ModelCheckpoint
) -> None:
    """Write ``checkpoint`` of ``model_type`` to ``path`` atomically, creating parent folders."""
    write_checkpoint_file(
        path, model_type, version, settings_to_dict(checkpoint.config), checkpoint.model_state,
        checkpoint.metadata, checkpoint.training_state,
    )  # fmt: skip


def load_model_checkpoint(
    path: Path,
    model_type: str,
    version: int,
    train_command: str,
    config_from_dict: Callable[[dict], ConfigT],
) -> ModelCheckpoint[ConfigT]:
    """Read a checkpoint of ``model_type``; :class:`CheckpointError` says what is wrong with
    a bad file (``train_command``: how to make one)."""
    path = Path(path)
    payload = read_checkpoint_file(path, model_type, version, train_command)
    try:
        config = config_from_dict(payload["config"])
        return ModelCheckpoint(
            config, payload["model"], payload["metadata"], payload["training_state"]
        )
    except (KeyError, TypeError, UserError) as error:
        raise CheckpointError(f"{path} is incompatible with this simgrasp: {error}") from error


def resumable(checkpoint: ModelCheckpoint[ConfigT], path: Path, config: ConfigT, hint: str):
    """``checkpoint`` (read from ``path``) if training can continue from it with ``config``;
    a :class:`UserError` otherwise (``hint``: which options to change)."""
    if checkpoint.config != config:
        raise UserError(
            f"cannot resume from {path}: it was trained with {checkpoint.config}, "
            f"not {config}; {hint}"
        )
    if checkpoint.training_state is None:
        raise CheckpointError(f"{path} holds no optimiser state to resume from")
    return checkpoint


NetworkT = TypeVar("NetworkT", bound=torch.nn.Module)


def with_weights(network: NetworkT, checkpoint: ModelCheckpoint, source: Path | str, what: str):
    """``network`` (built from ``checkpoint.config``) with the checkpoint's weights, CPU, in
    eval mode; a :class:`CheckpointError` if they do not fit ``what`` (the network, in words)."""
    mismatch = weights_mismatch(network.state_dict(), checkpoint.model_state)
    if mismatch is not None:
        raise CheckpointError(f"{source}: weights do not fit {what}: {mismatch}")
    try:
        network.load_state_dict(checkpoint.model_state)
    except (RuntimeError, TypeError, AttributeError) as error:
        first_line = str(error).strip().splitlines()[0][:200] if str(error).strip() else ""
        raise CheckpointError(
            f"{source}: weights do not fit {what}: {type(error).__name__}: {first_line}"
        ) from None
    return network.eval()


def weights_mismatch(expected: dict, found: object) -> str | None:
    """One line on how the state dict ``found`` differs from a network's ``expected`` one
    (counts of missing, unexpected and other-shaped entries, the first of each), or None
    when every entry is there with its shape."""
    if not isinstance(found, dict):
        return f"the file's weights are a {type(found).__name__}, not a state dict"
    missing = [k for k in expected if k not in found]
    unexpected = [k for k in found if k not in expected]
    reshaped = [
        k
        for k in expected
        if k in found and tuple(getattr(found[k], "shape", ())) != tuple(expected[k].shape)
    ]
    parts = []
    if missing:
        parts.append(f"{len(missing)} missing (first: {missing[0]})")
    if unexpected:
        parts.append(f"{len(unexpected)} unexpected (first: {unexpected[0]})")
    if reshaped:
        k = reshaped[0]
        parts.append(
            f"{len(reshaped)} of another shape (first: {k}, {list(found[k].shape)} in the file, "
            f"{list(expected[k].shape)} here)"
        )
    if not parts:
        return None
    return "; ".join(parts) + " (a checkpoint of another architecture or configuration)"
