"""The whole pipeline learns: generated Cornell-format bars, light model, CPU, bounded steps."""

import json

import numpy as np
import pytest

from simgrasp.data import write_bar_dataset
from simgrasp.detectors.common.evaluation import accuracy, evaluate
from simgrasp.detectors.oriented_anchor.checkpoint import load_checkpoint, model_from_checkpoint
from simgrasp.detectors.oriented_anchor.config import DetectorConfig
from simgrasp.detectors.oriented_anchor.inference import Detector
from simgrasp.detectors.oriented_anchor.training import TrainConfig, train
from simgrasp.errors import UserError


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


def _losses(log):
    return [json.loads(line)["loss"] for line in log.read_text().splitlines()]


def test_a_run_stopped_inside_an_epoch_resumes_with_its_remaining_batches(tmp_path):
    """Stopped after 2 of an epoch's 3 batches, the resumed run trains the third and the next
    epoch: the same 6 steps, losses and weights as the uninterrupted run (no augmentation, so
    the shuffled order is the only draw)."""
    dataset = write_bar_dataset(tmp_path / "bars", 6, np.random.default_rng(0), num_objects=3)
    config = DetectorConfig()
    settings = dict(epochs=2, batch_size=2, augment=False, checkpoint_every_epochs=1)
    whole = train(
        dataset, range(6), config, TrainConfig(**settings), tmp_path / "w.pt", tmp_path / "w.jsonl"
    )
    cut = tmp_path / "c.pt"
    stopped = train(
        dataset, range(6), config, TrainConfig(**settings, max_steps=2), cut, tmp_path / "c.jsonl"
    )
    assert (stopped.metadata["epoch"], stopped.metadata["step"]) == (0, 2)
    resumed = train(
        dataset, range(6), config, TrainConfig(**settings), cut, tmp_path / "c.jsonl", resume=cut
    )
    assert resumed.metadata["step"] == 6 and resumed.metadata["epoch"] == 2
    steps = [json.loads(line)["step"] for line in (tmp_path / "c.jsonl").read_text().splitlines()]
    assert steps == list(range(6))
    np.testing.assert_allclose(
        _losses(tmp_path / "c.jsonl"), _losses(tmp_path / "w.jsonl"), rtol=1e-5
    )
    for name, value in whole.model_state.items():
        np.testing.assert_allclose(resumed.model_state[name].numpy(), value.numpy(), atol=1e-5)


def test_a_spent_time_budget_stops_before_the_next_step_and_leaves_a_resumable_checkpoint(
    tmp_path,
):
    dataset = write_bar_dataset(tmp_path / "bars", 4, np.random.default_rng(1), num_objects=2)
    out = tmp_path / "t.pt"
    stopped = train(
        dataset,
        range(4),
        DetectorConfig(),
        TrainConfig(epochs=1, batch_size=2, max_minutes=0.0),
        out,
    )
    assert stopped.metadata["step"] == 0 and load_checkpoint(out).training_state is not None
    resumed = train(
        dataset, range(4), DetectorConfig(), TrainConfig(epochs=1, batch_size=2), out, resume=out
    )
    assert resumed.metadata["step"] == 2
    with pytest.raises(UserError):
        TrainConfig(max_minutes=-1.0)
