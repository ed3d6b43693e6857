"""Training a GG-CNN: Adam on the summed MSE of its four maps, online augmentation.

Loss (GG-CNN's): ``MSE(Q) + MSE(cos 2θ) + MSE(sin 2θ) + MSE(W)``, each the mean over every
pixel of the batch, against the target maps of :mod:`simgrasp.detectors.ggcnn.targets`. With
``unlabelled = "ignored"`` each is the mean over the supervised pixels only
(:func:`~simgrasp.detectors.ggcnn.targets.supervised_pixels`: off the objects, or in a
label's centre third). The training
images are the detector's (:class:`simgrasp.detectors.common.training_data.TrainingImages`: the
paper's augmentation of :mod:`simgrasp.data.augment`, ±50 px, ±30°, flips, or the plain
centre crop), read in the input mode of :class:`~simgrasp.detectors.ggcnn.model.GGCNNConfig`.

Determinism: epoch ``e`` shuffles and augments with ``numpy.random.default_rng([seed, e])``
and the weights start from ``torch.manual_seed(seed)``, so a run resumed from an epoch-end
checkpoint draws what the uninterrupted run would have. A checkpoint is written after every
epoch; ``resume`` continues after the last completed one (to ``epochs`` in all).

Log: one JSON line per epoch, ``{"epoch": epochs completed, "step": optimiser steps so far,
"loss", "quality", "cos", "sin", "width": the epoch's mean loss terms, "images": images per
epoch, "epoch_s": the epoch's wall time [s], data preparation and checkpoint included}``.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F

from simgrasp.data.augment import AugmentConfig
from simgrasp.data.cornell import CornellDataset
from simgrasp.detectors.common.checkpoint_file import resumable
from simgrasp.detectors.common.training_data import UNLABELLED_MODES, TrainingImages
from simgrasp.detectors.ggcnn.checkpoint import (
    GGCNNCheckpoint,
    load_ggcnn_file,
    save_ggcnn_checkpoint,
)
from simgrasp.detectors.ggcnn.model import GGCNN, MAP_NAMES, GGCNNConfig, images_to_tensor
from simgrasp.detectors.ggcnn.targets import grasp_maps, supervised_pixels
from simgrasp.errors import UserError


@dataclass(frozen=True)
class GGCNNTrainConfig:
    """Training settings (defaults: GG-CNN's Adam, learning rate 1e-3, batch 8, and its
    targets: Q = 0 on every unlabelled pixel; ``unlabelled`` one of
    :data:`~simgrasp.detectors.common.training_data.UNLABELLED_MODES`)."""

    epochs: int = 10
    batch_size: int = 8
    learning_rate: float = 1e-3
    augment: bool = True
    seed: int = 0
    unlabelled: str = "negative"

    def __post_init__(self) -> None:
        if self.unlabelled not in UNLABELLED_MODES:
            raise UserError(
                f"unlabelled pixels are {' or '.join(UNLABELLED_MODES)}, not {self.unlabelled!r}"
            )
        if self.epochs < 1 or self.batch_size < 1 or not self.learning_rate > 0:
            raise UserError(
                "epochs and batch size must be at least 1 and the learning rate above 0, got "
                f"{self.epochs}, {self.batch_size}, {self.learning_rate}"
            )


#: Called after every epoch with that epoch's log row.
Progress = Callable[[dict], None]


def map_losses(
    predicted: torch.Tensor, targets: torch.Tensor, supervised: torch.Tensor | None = None
) -> dict[str, torch.Tensor]:
    """Per-map MSE of ``predicted`` and ``targets`` ``(B, 4, H, W)``, keyed by
    :data:`MAP_NAMES`: the mean over every pixel, or over those where ``supervised (B, H, W)
    bool`` holds (zero where none does)."""
    if supervised is None:
        return {
            name: F.mse_loss(predicted[:, i], targets[:, i]) for i, name in enumerate(MAP_NAMES)
        }
    weight = supervised.to(predicted.dtype)
    count = weight.sum().clamp(min=1.0)
    return {
        name: ((predicted[:, i] - targets[:, i]) ** 2 * weight).sum() / count
        for i, name in enumerate(MAP_NAMES)
    }


def training_batch(
    images: TrainingImages,
    positions: np.ndarray,
    config: GGCNNConfig,
    rng: np.random.Generator,
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """``(inputs (B, S, S, C) uint8, targets (B, 4, S, S) float32, supervised (B, S, S) bool
    or None)`` of training samples; ``supervised`` when the images serve their object pixels
    (``unlabelled = "ignored"``)."""
    batch = images.batch(positions, rng)
    size = batch.images.shape[1:3]
    targets = np.stack(
        [
            grasp_maps(batch.gt_rects[batch.gt_image == i], size, config.width_scale_px)
            for i in range(len(batch.images))
        ]
    )
    supervised = None
    if batch.object_pixels is not None:
        supervised = np.stack(
            [
                supervised_pixels(
                    batch.gt_rects[batch.gt_image == i],
                    batch.negative_rects[batch.negative_image == i],
                    batch.object_pixels[i],
                )
                for i in range(len(batch.images))
            ]
        )
    return config.select_channels(batch.images), targets, supervised


def _resume_state(path: Path, config: GGCNNConfig) -> GGCNNCheckpoint:
    return resumable(load_ggcnn_file(path), path, config, "use the same --input")


def train_ggcnn(
    dataset: CornellDataset,
    indices: Sequence[int] | np.ndarray,
    config: GGCNNConfig,
    train_config: GGCNNTrainConfig,
    out: Path,
    log_path: Path | None = None,
    resume: Path | None = None,
    device: torch.device | str = "cpu",
    progress: Progress | None = None,
) -> GGCNNCheckpoint:
    """Train on ``dataset[indices]``; write a checkpoint to ``out`` after every epoch and
    return the last. ``log_path`` receives one JSON line per epoch (module docstring)."""
    device = torch.device(device)
    torch.manual_seed(train_config.seed)
    torch.set_flush_denormal(True)  # process-wide; see oriented_anchor's Detector
    model = GGCNN(config).to(device)
    optimizer = torch.optim.Adam(model.parameters(), lr=train_config.learning_rate)
    epoch, step = 0, 0
    if resume is not None:
        state = _resume_state(Path(resume), config)
        assert state.training_state is not None  # _resume_state raised otherwise
        model.load_state_dict(state.model_state)
        optimizer.load_state_dict(state.training_state["optimizer"])
        epoch, step = state.training_state["epoch"], state.training_state["step"]

    size = config.input_size_px
    augmentation = AugmentConfig(crop_size_px=size) if train_config.augment else None
    images = TrainingImages(
        dataset,
        indices,
        config.detector_input_mode,
        size,
        augmentation,
        object_regions=train_config.unlabelled == "ignored",
    )
    steps_per_epoch = math.ceil(len(images) / train_config.batch_size)
    metadata = {
        "train_config": asdict(train_config),
        "data": str(dataset.root),
        "num_train_images": len(images),
        "train_image_ids": [dataset.image_ids[int(i)] for i in images.indices],
    }

    def checkpoint() -> GGCNNCheckpoint:
        result = GGCNNCheckpoint(
            config,
            {k: v.detach().cpu() for k, v in model.state_dict().items()},
            metadata | {"epoch": epoch, "step": step},
            {"optimizer": optimizer.state_dict(), "epoch": epoch, "step": step},
        )
        save_ggcnn_checkpoint(out, result)
        return result

    if log_path is not None:
        Path(log_path).parent.mkdir(parents=True, exist_ok=True)
    result = None
    while epoch < train_config.epochs:
        tic = time.perf_counter()
        model.train()
        rng = np.random.default_rng([train_config.seed, epoch])
        order = rng.permutation(len(images))
        sums = dict.fromkeys(("loss", *MAP_NAMES), 0.0)
        for b in range(steps_per_epoch):
            positions = order[b * train_config.batch_size : (b + 1) * train_config.batch_size]
            inputs, targets, supervised = training_batch(images, positions, config, rng)
            terms = map_losses(
                model(images_to_tensor(inputs, device)),
                torch.from_numpy(targets).to(device),
                None if supervised is None else torch.from_numpy(supervised).to(device),
            )
            loss = sum(terms.values(), torch.zeros((), device=device))
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            step += 1
            for name, value in (("loss", loss), *terms.items()):
                sums[name] += float(value.item()) / steps_per_epoch
        epoch += 1
        result = checkpoint()
        row = {"epoch": epoch, "step": step, **sums, "images": len(images)}
        row["epoch_s"] = time.perf_counter() - tic
        if log_path is not None:
            with Path(log_path).open("a") as log:
                log.write(json.dumps(row) + "\n")
        if progress is not None:
            progress(row)
    return result if result is not None else checkpoint()  # resumed after the last epoch
