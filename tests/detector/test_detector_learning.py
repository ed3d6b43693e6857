"""The whole pipeline learns: generated Cornell-format bars, light model, CPU, bounded steps."""

import json

import numpy as np
import pytest

from simgrasp.data import write_bar_dataset
from simgrasp.detector import (
    Detector,
    DetectorConfig,
    TrainConfig,
    accuracy,
    evaluate,
    load_checkpoint,
    model_from_checkpoint,
    train,
)


@pytest.mark.slow
def test_light_model_learns_generated_bars(tmp_path):
    dataset = write_bar_dataset(tmp_path / "bars", 16, np.random.default_rng(0))
    config = DetectorConfig()  # the light default backbone, C4, k = 4, RGD
    # 60 steps of one batch of all 16 images; no augmentation, so the test set is seen as is.
    # A larger constant learning rate than the paper's: random weights, a few dozen steps.
    train_config = TrainConfig(
        epochs=60, learning_rate=0.01, lr_decay=0.0, augment=False, checkpoint_every_epochs=30
    )
    log = tmp_path / "log.jsonl"
    checkpoint = train(dataset, range(16), config, train_config, tmp_path / "bars.pt", log)
    losses = [json.loads(line)["loss"] for line in log.read_text().splitlines()]
    assert len(losses) == 60 and losses[-1] < 0.2 * losses[0]
    rows = evaluate(Detector(model_from_checkpoint(checkpoint), "cpu"), dataset, range(16))
    assert accuracy(rows) >= 0.9
    assert load_checkpoint(tmp_path / "bars.pt").metadata["epoch"] == 60
