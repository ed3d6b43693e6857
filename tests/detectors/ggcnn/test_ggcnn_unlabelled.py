"""GG-CNN with ``--unlabelled ignored``: the pixels it trains on (off the objects, or in a
label's centre third), the loss as their mean, and a tiny fit where a bar labelled at one
of its three grasps keeps a high quality at the other two only when they are ignored."""

import numpy as np
import pytest
import torch

from simgrasp.cli.main import main
from simgrasp.data import BarScene, write_bar_dataset
from simgrasp.data.cornell import sample_stem, write_rectangles
from simgrasp.data.synthetic import draw_bar
from simgrasp.detectors.common.input import make_detector_input
from simgrasp.detectors.ggcnn import (
    GGCNNConfig,
    GGCNNTrainConfig,
    ggcnn_from_checkpoint,
    load_ggcnn_file,
    map_losses,
    supervised_pixels,
    train_ggcnn,
)
from simgrasp.detectors.ggcnn.model import images_to_tensor
from simgrasp.errors import UserError


def test_the_supervised_pixels_are_the_table_and_the_labels_centre_thirds():
    objects = np.zeros((20, 30), dtype=bool)
    objects[5:15, 5:25] = True  # a block on the table
    grasp = np.array([[10.0, 10.0, 9.0, 4.0, 0.0]])  # centre third: |x - 10| <= 1.5, |y - 10| <= 2
    negative = np.array([[20.0, 7.0, 6.0, 2.0, 90.0]])  # jaw along y: |y - 7| <= 1, |x - 20| <= 1
    supervised = supervised_pixels(grasp, negative, objects)
    expected = ~objects
    expected[8:13, 9:12] = True
    expected[6:9, 19:22] = True
    np.testing.assert_array_equal(supervised, expected)
    # no labels: the table only; no object: everything
    np.testing.assert_array_equal(
        supervised_pixels(np.zeros((0, 5)), np.zeros((0, 5)), objects), ~objects
    )
    assert supervised_pixels(grasp, negative, np.zeros_like(objects)).all()


def test_the_masked_loss_is_each_map_s_mean_over_the_supervised_pixels():
    rng = np.random.default_rng(0)
    predicted, targets = rng.normal(size=(2, 2, 4, 6, 7))
    supervised = rng.random((2, 6, 7)) < 0.3
    terms = map_losses(
        torch.from_numpy(predicted), torch.from_numpy(targets), torch.from_numpy(supervised)
    )
    for i, value in enumerate(terms.values()):
        squared = (predicted[:, i] - targets[:, i]) ** 2
        assert float(value) == pytest.approx(squared[supervised].mean(), rel=1e-12)
    everywhere = map_losses(torch.from_numpy(predicted), torch.from_numpy(targets))
    assert float(everywhere["quality"]) == pytest.approx(
        ((predicted[:, 0] - targets[:, 0]) ** 2).mean()
    )


SMALL_BARS = BarScene(
    image_hw=(96, 96),
    length_px=(60.0, 70.0),
    thickness_px=(10.0, 14.0),
    centre_jitter_px=8.0,
    margin_px=6.0,
    plate_px=12.0,
)
CONFIG = GGCNNConfig(input_size_px=96)


def _quality(checkpoint, rgb: np.ndarray, depth_m: np.ndarray) -> np.ndarray:
    model = ggcnn_from_checkpoint(checkpoint).eval()
    inputs = CONFIG.select_channels(make_detector_input(rgb, depth_m, CONFIG.detector_input_mode))
    with torch.inference_mode():
        return model(images_to_tensor(inputs[None], "cpu"))[0, 0].numpy()


def test_a_bar_labelled_at_one_grasp_keeps_its_other_grasps_only_when_unlabelled_is_ignored(
    tmp_path,
):
    torch.set_num_threads(1)
    train = write_bar_dataset(tmp_path / "bars", 16, np.random.default_rng(0), scene=SMALL_BARS)
    for image_id in train.image_ids:  # keep the middle of each bar's three grasps
        index = train.image_ids.index(image_id)
        write_rectangles(train.root / f"{sample_stem(image_id)}cpos.txt", train[index].grasps[1:2])
    # 60 epochs of 2 batches of 8 = 120 Adam steps on the images as they are
    settings = {"epochs": 60, "learning_rate": 3e-3, "augment": False}
    quality_at_unlabelled, quality_on_table = {}, {}
    rng = np.random.default_rng(7)
    fresh = [draw_bar(rng, SMALL_BARS) for _ in range(6)]
    for mode in ("negative", "ignored"):
        checkpoint = train_ggcnn(
            train,
            range(16),
            CONFIG,
            GGCNNTrainConfig(**settings, unlabelled=mode),
            tmp_path / f"{mode}.pt",
        )
        assert (
            load_ggcnn_file(tmp_path / f"{mode}.pt").metadata["train_config"]["unlabelled"] == mode
        )
        at, table = [], []
        for rgb, depth_m, grasps in fresh:  # unseen bars: Q at the two outer grasps' centres
            q = _quality(checkpoint, rgb, depth_m)
            for x, y in np.rint(grasps[[0, 2], :2]).astype(int):
                at.append(q[y, x])
            table.append(q[depth_m == depth_m.max()].mean())
        quality_at_unlabelled[mode], quality_on_table[mode] = np.mean(at), np.mean(table)
    # Measured: Q 0.09 at the outer grasps with Q = 0 taught there (0.24 at the labelled
    # middle), 0.80 with them ignored; the table's mean Q is 0.000 in both.
    assert quality_at_unlabelled["ignored"] > 0.5
    assert quality_at_unlabelled["ignored"] > quality_at_unlabelled["negative"] + 0.4
    assert max(quality_on_table.values()) < 0.05


def test_an_unknown_mode_is_a_user_error_and_exit_2_from_the_cli(tmp_path, capsys):
    with pytest.raises(UserError, match="unlabelled pixels are negative or ignored"):
        GGCNNTrainConfig(unlabelled="positive")
    with pytest.raises(SystemExit) as stop:
        main(
            [
                "ggcnn",
                "train",
                "--data",
                str(tmp_path / "bars"),
                "--out",
                str(tmp_path / "m.pt"),
                "--unlabelled",
                "positive",
            ]
        )
    assert stop.value.code == 2
    assert "invalid choice: 'positive'" in capsys.readouterr().err
