"""``--unlabelled ignored``: which anchors hard negative mining may choose, cell by cell, and
a training step that never mines where no label speaks."""

import numpy as np
import pytest
import torch

from simgrasp.cli.main import main
from simgrasp.data import write_bar_dataset
from simgrasp.data.augment import AugmentConfig
from simgrasp.detectors.common.training_data import TrainingImages
from simgrasp.detectors.oriented_anchor.anchors import AnchorGrid
from simgrasp.detectors.oriented_anchor.checkpoint import load_checkpoint
from simgrasp.detectors.oriented_anchor.config import DetectorConfig
from simgrasp.detectors.oriented_anchor.loss import hard_negative_mask
from simgrasp.detectors.oriented_anchor.matching import MATCHERS
from simgrasp.detectors.oriented_anchor.model import GraspNet
from simgrasp.detectors.oriented_anchor.training import TrainConfig, train, train_step
from simgrasp.detectors.oriented_anchor.unlabelled import (
    labelled_cells,
    negative_candidates,
    object_cells,
)
from simgrasp.errors import UserError

GRID = AnchorGrid(grid_hw=(4, 5), stride_px=16, size_px=24.0, k=4)  # a 64 x 80 px image


def test_a_cell_shows_an_object_when_any_of_its_pixels_does():
    pixels = np.zeros((2, 64, 80), dtype=bool)
    pixels[0, 3, 17] = True  # row 0, col 1
    pixels[1, 47, 79] = True  # row 2, col 4 (the last pixel of the cell)
    pixels[1, 48, 0] = True  # row 3, col 0
    cells = object_cells(GRID, pixels).reshape(2, 4, 5)
    assert [np.argwhere(c).tolist() for c in cells] == [[[0, 1]], [[2, 4], [3, 0]]]


def test_a_label_marks_the_cell_of_its_centre_in_its_own_image():
    rects = np.array([[40.0, 40.0, 30, 10, 0], [15.4, 0.0, 30, 10, 45], [200.0, 5, 30, 10, 0]])
    cells = labelled_cells(GRID, rects, np.array([1, 0, 1]), 2).reshape(2, 4, 5)
    assert np.argwhere(cells[0]).tolist() == [[0, 0]]  # x 15.4 < 15.5: still column 0
    assert np.argwhere(cells[1]).tolist() == [[2, 2]]  # the third lies outside the grid


def test_the_candidates_are_table_cells_and_labelled_cells_with_all_their_angles():
    pixels = np.zeros((1, 64, 80), dtype=bool)
    pixels[0, :32, :] = True  # an object over rows 0 and 1
    label = np.array([[20.0, 20.0, 30, 10, 30]])  # centre in row 1, col 1
    eligible = negative_candidates(GRID, pixels, label, np.array([0])).reshape(4, 5, 4)
    expected_cells = np.zeros((4, 5), dtype=bool)
    expected_cells[2:] = True
    expected_cells[1, 1] = True
    np.testing.assert_array_equal(eligible, np.repeat(expected_cells[..., None], 4, axis=-1))


def test_mining_takes_the_hardest_eligible_negatives_only():
    torch.manual_seed(3)
    logits = torch.randn(2, 30, 2)
    positive = torch.zeros(2, 30, dtype=torch.bool)
    positive[0, 0] = True
    positive[1, :3] = True
    eligible = torch.zeros(2, 30, dtype=torch.bool)
    eligible[0, 10:20] = True
    eligible[1, [0, 1, 25, 26]] = True  # two of them positive: 2 candidates left, quota 9
    mask = hard_negative_mask(logits, positive, ratio=3, eligible=eligible)
    assert mask.sum(dim=1).tolist() == [3, 2]
    assert np.flatnonzero(mask[1].numpy()).tolist() == [25, 26]
    p_graspable = torch.softmax(logits, dim=-1)[0, 10:20, 1].numpy()
    assert set(np.flatnonzero(mask[0].numpy())) == set(10 + np.argsort(-p_graspable)[:3])
    np.testing.assert_array_equal(
        hard_negative_mask(logits, positive, 3, torch.ones(2, 30, dtype=torch.bool)),
        hard_negative_mask(logits, positive, 3),
    )


def test_the_object_mask_and_the_negatives_follow_the_augmentation(tmp_path):
    dataset = write_bar_dataset(tmp_path / "bars", 2, np.random.default_rng(4))
    images = TrainingImages(dataset, [0, 1], "rgd", 320, AugmentConfig(), object_regions=True)
    plain = TrainingImages(dataset, [0, 1], "rgd", 320, AugmentConfig())
    served = images.example(0, np.random.default_rng(5))
    reference = plain.example(0, np.random.default_rng(5))  # the same draw without the mask
    np.testing.assert_array_equal(served.image, reference.image)
    np.testing.assert_allclose(served.grasps, reference.grasps)
    # The mask is where the served depth (blue: min/max normalised, the bar 0, the table 255)
    # shows the bar; the pixels on its edge, which the bilinear warp blends, aside.
    blue = served.image[..., 2]
    in_crop = served.image[..., :2].max(axis=-1) > 0  # not the zero border of the warp
    assert served.object_pixels[(blue == 0) & in_crop].all()
    assert not served.object_pixels[blue == 255].any()
    assert served.object_pixels.sum() > 0.9 * ((blue == 0) & in_crop).sum() > 1000
    np.testing.assert_array_equal(served.negatives, np.zeros((0, 5)))  # the bars have no cneg


def test_a_step_with_unlabelled_ignored_never_mines_an_unlabelled_object_cell(tmp_path):
    dataset = write_bar_dataset(tmp_path / "bars", 4, np.random.default_rng(6))
    config = DetectorConfig()
    images = TrainingImages(dataset, range(4), "rgd", 320, None, object_regions=True)
    batch = images.batch(np.arange(4), np.random.default_rng(0))
    grid = config.anchor_grid((320, 320))
    torch.manual_seed(0)
    model = GraspNet(config)
    optimizer = torch.optim.SGD(model.parameters(), lr=1e-3)
    train_config = TrainConfig(unlabelled="ignored")
    row = train_step(model, optimizer, batch, MATCHERS["angle"], grid, config.coder(), train_config)
    eligible = negative_candidates(grid, batch.object_pixels, batch.gt_rects, batch.gt_image)
    on_object_unlabelled = ~eligible.reshape(4, -1, 4)[..., 0]
    assert on_object_unlabelled.sum() > 0  # the bars cover cells no grasp centre is in
    # The mined negatives are min(3 P_i, eligible) per image, which the step reports.
    match = MATCHERS["angle"](grid, batch.gt_rects, batch.gt_image, 4)
    quota = np.minimum(3 * match.positive.sum(1), (eligible & ~match.positive).sum(1))
    assert row["negatives"] == int(quota.sum())


def test_an_unknown_mode_is_a_user_error():
    with pytest.raises(UserError, match="negative or ignored"):
        TrainConfig(unlabelled="positive")


def test_the_checkpoint_records_how_unlabelled_anchors_were_treated(tmp_path):
    dataset = write_bar_dataset(tmp_path / "bars", 2, np.random.default_rng(7))
    settings = TrainConfig(epochs=1, batch_size=2, unlabelled="ignored", max_steps=1)
    checkpoint = train(dataset, range(2), DetectorConfig(), settings, tmp_path / "b.pt")
    assert checkpoint.metadata["train_config"]["unlabelled"] == "ignored"
    assert load_checkpoint(tmp_path / "b.pt").metadata["train_config"]["unlabelled"] == "ignored"


def test_the_cli_refuses_an_unknown_mode_with_exit_2(tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        main(
            ["train", "--data", str(tmp_path), "--out", str(tmp_path / "x.pt"), "--unlabelled", "x"]
        )
    assert stop.value.code == 2
    assert "invalid choice: 'x'" in capsys.readouterr().err
