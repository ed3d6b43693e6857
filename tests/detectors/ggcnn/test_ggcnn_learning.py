"""GG-CNN learns: generated Cornell-format bars, CPU, a bounded number of steps; and a
resumed run equals the uninterrupted one."""

import json

import numpy as np
import torch

from simgrasp.data import BarScene, write_bar_dataset
from simgrasp.detectors.common.evaluation import accuracy, evaluate
from simgrasp.detectors.ggcnn import (
    GGCNNConfig,
    GGCNNDetector,
    GGCNNTrainConfig,
    ggcnn_from_checkpoint,
    load_ggcnn_file,
    train_ggcnn,
)

#: Bars scaled to 96 x 96 images (a tenth of the pixels of 320 x 320, so a step is cheap):
#: grasp openings of 22..26 px, plates of 12 px (the decoded h = w / 2 is 11..13 px).
SMALL_BARS = BarScene(
    image_hw=(96, 96),
    length_px=(40.0, 60.0),
    thickness_px=(10.0, 14.0),
    centre_jitter_px=12.0,
    margin_px=6.0,
    plate_px=12.0,
)
CONFIG = GGCNNConfig(input_size_px=96)


def test_ggcnn_learns_generated_bars(tmp_path):
    torch.set_num_threads(1)  # a shared 2-core machine: see tests/detector/conftest.py
    train = write_bar_dataset(tmp_path / "train", 16, np.random.default_rng(0), scene=SMALL_BARS)
    fresh = write_bar_dataset(tmp_path / "fresh", 16, np.random.default_rng(1), scene=SMALL_BARS)
    # 40 epochs of 2 batches of 8 = 80 Adam steps; no augmentation, so the training images
    # are seen as is. A larger learning rate than GG-CNN's 1e-3: a few dozen steps.
    settings = GGCNNTrainConfig(epochs=40, learning_rate=3e-3, augment=False)
    log = tmp_path / "log.jsonl"
    checkpoint = train_ggcnn(train, range(16), CONFIG, settings, tmp_path / "bars.pt", log)
    rows = [json.loads(line) for line in log.read_text().splitlines()]
    assert [r["epoch"] for r in rows] == list(range(1, 41)) and rows[-1]["step"] == 80
    assert rows[-1]["loss"] < 0.3 * rows[0]["loss"]
    detector = GGCNNDetector(ggcnn_from_checkpoint(checkpoint), "cpu")
    # Measured: 1.0 on both (the final loss is ~0.17 of the first epoch's).
    assert accuracy(evaluate(detector, train, range(16))) >= 0.9
    assert accuracy(evaluate(detector, fresh, range(16))) >= 0.75
    assert load_ggcnn_file(tmp_path / "bars.pt").metadata["epoch"] == 40


def test_a_resumed_run_equals_the_uninterrupted_one(tmp_path):
    torch.set_num_threads(1)
    data = write_bar_dataset(tmp_path / "bars", 6, np.random.default_rng(0), scene=SMALL_BARS)
    config = GGCNNConfig(input_size_px=48)  # augmented 48 px crops of the 96 px images
    settings = GGCNNTrainConfig(epochs=2, batch_size=4)
    whole = train_ggcnn(data, range(6), config, settings, tmp_path / "whole.pt")
    first = GGCNNTrainConfig(epochs=1, batch_size=4)
    train_ggcnn(data, range(6), config, first, tmp_path / "part.pt", tmp_path / "part.jsonl")
    resumed = train_ggcnn(
        data,
        range(6),
        config,
        settings,
        tmp_path / "part.pt",
        tmp_path / "part.jsonl",
        resume=tmp_path / "part.pt",
    )
    assert resumed.metadata["epoch"] == whole.metadata["epoch"] == 2
    for name, weights in whole.model_state.items():
        torch.testing.assert_close(resumed.model_state[name], weights, rtol=0, atol=0)
    assert len((tmp_path / "part.jsonl").read_text().splitlines()) == 2
    assert resumed.metadata["train_image_ids"] == list(data.image_ids)
