"""K-fold cross-validation: train on each fold's training images, evaluate on its test images.

Writes, under ``out_dir``: ``fold{i}.pt`` (checkpoint), ``fold{i}.log.jsonl`` (training log),
``fold{i}.rows.jsonl`` (evaluation rows) and ``cv.json`` (per-fold and mean tables).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path

import numpy as np
import torch

from simgrasp.data.cornell import CornellDataset
from simgrasp.data.splits import make_folds
from simgrasp.detectors.common.evaluation import evaluate, mean_tables, paper_tables
from simgrasp.detectors.oriented_anchor.checkpoint import model_from_checkpoint
from simgrasp.detectors.oriented_anchor.config import DetectorConfig
from simgrasp.detectors.oriented_anchor.inference import Detector
from simgrasp.detectors.oriented_anchor.training import Progress, TrainConfig, train


def cross_validate(
    dataset: CornellDataset,
    split: str,
    num_folds: int,
    model_config: DetectorConfig,
    train_config: TrainConfig,
    out_dir: Path,
    device: torch.device | str = "cpu",
    pretrained: Path | None = None,
    progress: Progress | None = None,
    on_fold: Callable[[int, dict], None] | None = None,
) -> dict:
    """Run the folds of ``split`` (drawn with ``train_config.seed``); return ``cv.json``'s dict."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    folds = make_folds(
        split, dataset.object_ids, num_folds, np.random.default_rng(train_config.seed)
    )
    fold_tables = []
    for fold in folds:
        checkpoint = train(
            dataset,
            fold.train,
            model_config,
            train_config,
            out_dir / f"fold{fold.index}.pt",
            log_path=out_dir / f"fold{fold.index}.log.jsonl",
            pretrained=pretrained,
            device=device,
            progress=progress,
        )
        detector = Detector(model_from_checkpoint(checkpoint), device)
        rows = evaluate(detector, dataset, fold.test)
        with (out_dir / f"fold{fold.index}.rows.jsonl").open("w") as file:
            file.writelines(json.dumps(r.to_dict()) + "\n" for r in rows)
        tables = paper_tables(rows)
        fold_tables.append(tables)
        if on_fold is not None:
            on_fold(fold.index, tables)
    result = {
        "split": split,
        "folds": fold_tables,
        "mean": mean_tables(fold_tables),
        "test_images": [len(f.test) for f in folds],
        "model_config": model_config.to_dict(),
        "train_config": asdict(train_config),
        "data": str(dataset.root),
    }
    (out_dir / "cv.json").write_text(json.dumps(result, indent=2))
    return result
