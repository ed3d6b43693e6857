"""GG-CNN checkpoints: identical detections after a round trip, dispatch by the stored model
type through the entry points, and clear errors for the wrong files."""

import numpy as np
import pytest
import torch

import simgrasp
from simgrasp.camera_model import CameraIntrinsics
from simgrasp.data import draw_bar
from simgrasp.detectors.common.checkpoint_file import CheckpointError
from simgrasp.detectors.ggcnn import (
    GGCNN,
    GGCNN_FORMAT,
    GGCNNCheckpoint,
    GGCNNConfig,
    GGCNNDetector,
    load_ggcnn_file,
    save_ggcnn_checkpoint,
)
from simgrasp.errors import UserError
from simgrasp.policies.base import View
from simgrasp.policies.learned import DETECTOR_THREADS, LearnedPolicy
from simgrasp.policies.registry import DEFAULT_CHECKPOINT


def _saved(path, config=GGCNNConfig()):
    torch.manual_seed(0)
    model = GGCNN(config).eval()
    save_ggcnn_checkpoint(path, GGCNNCheckpoint(config, model.state_dict(), {"epoch": 3}))
    return model


def _view() -> View:
    rgb, depth, _ = draw_bar(np.random.default_rng(0))
    return View(rgb, depth, CameraIntrinsics.from_fovy(320, 320, 20.0))


def test_round_trip_gives_identical_detections(tmp_path):
    path = tmp_path / "ggcnn.pt"
    model = _saved(path, GGCNNConfig(input_mode="rgd"))
    view = _view()
    before = GGCNNDetector(model, "cpu").detect(view.rgb, view.depth_m, score_threshold=0.0)
    after = GGCNNDetector.from_checkpoint(path, "cpu").detect(view.rgb, view.depth_m, 0.0)
    np.testing.assert_array_equal(before.rects, after.rects)
    np.testing.assert_array_equal(before.scores, after.scores)
    loaded = load_ggcnn_file(path)
    assert loaded.config == GGCNNConfig(input_mode="rgd") and loaded.metadata == {"epoch": 3}
    assert torch.load(path, weights_only=True)["format"] == GGCNN_FORMAT == "simgrasp-ggcnn"


def test_a_file_storing_the_ggcnn_model_type_is_a_ggcnn_policy_whatever_its_name(tmp_path):
    path = tmp_path / "weights"  # no .pt suffix: the stored model type decides
    _saved(path)
    torch.set_num_threads(2)
    policy = simgrasp.make_policy(str(path))
    assert (
        isinstance(policy, LearnedPolicy)
        and isinstance(policy.detector, GGCNNDetector)
        and policy.name == "weights"
    )
    assert torch.get_num_threads() == DETECTOR_THREADS
    found = policy(_view(), np.random.default_rng(0))
    assert isinstance(found, simgrasp.Detections) and len(found) >= 1
    by_name = simgrasp.make_policy(f"ggcnn:{path}")
    assert isinstance(by_name.detector, GGCNNDetector) and by_name.name == "weights"


def test_the_shipped_ggcnn_is_the_default_of_its_policy_name():
    policy = simgrasp.make_policy("ggcnn")
    assert (
        isinstance(policy, LearnedPolicy)
        and isinstance(policy.detector, GGCNNDetector)
        and policy.name == "ggcnn"
    )
    assert policy.detector.input_mode == "depth"


def test_wrong_files_are_reported_with_what_to_do(tmp_path):
    with pytest.raises(CheckpointError, match="model type is 'simgrasp-detector'"):
        load_ggcnn_file(DEFAULT_CHECKPOINT)
    with pytest.raises(CheckpointError, match="no checkpoint file.*simgrasp ggcnn train"):
        load_ggcnn_file(tmp_path / "missing.pt")
    path = tmp_path / "ggcnn.pt"
    _saved(path)
    payload = torch.load(path, weights_only=True)
    torch.save(payload | {"version": 99}, path)
    with pytest.raises(CheckpointError, match="version 99"):
        load_ggcnn_file(path)
    torch.save(payload | {"config": payload["config"] | {"input_mode": "rgd"}}, path)
    with pytest.raises(CheckpointError, match="weights do not fit a GG-CNN with 3 input"):
        GGCNNDetector.from_checkpoint(path)
    torch.save(payload | {"config": payload["config"] | {"input_mode": "ir"}}, path)
    with pytest.raises(CheckpointError, match="valid modes: depth, rgb, rgd"):
        load_ggcnn_file(path)
    with pytest.raises(UserError, match="policy ggcnn: no checkpoint at .*nowhere.pt") as error:
        simgrasp.make_policy(f"ggcnn:{tmp_path / 'nowhere.pt'}")
    assert "\n" not in str(error.value)
