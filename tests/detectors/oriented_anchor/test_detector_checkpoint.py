"""Checkpoints: identical outputs after a round trip; clear errors for bad files."""

import re

import numpy as np
import pytest
import torch

from simgrasp.data import draw_bar
from simgrasp.detectors.common.checkpoint_file import CheckpointError
from simgrasp.detectors.oriented_anchor.checkpoint import (
    Checkpoint,
    load_checkpoint,
    model_from_checkpoint,
    save_checkpoint,
)
from simgrasp.detectors.oriented_anchor.config import DetectorConfig
from simgrasp.detectors.oriented_anchor.inference import Detector
from simgrasp.detectors.oriented_anchor.model import GraspNet


def _saved(tmp_path, config=DetectorConfig()):
    torch.manual_seed(0)
    model = GraspNet(config).eval()
    path = tmp_path / "model.pt"
    save_checkpoint(path, Checkpoint(config, model.state_dict(), {"epoch": 3}))
    return model, path


def test_round_trip_gives_identical_detections(tmp_path):
    model, path = _saved(tmp_path)
    rgb, depth, _ = draw_bar(np.random.default_rng(0))
    before = Detector(model, "cpu").detect(rgb, depth, score_threshold=0.0)
    after = Detector.from_checkpoint(path, "cpu").detect(rgb, depth, score_threshold=0.0)
    np.testing.assert_array_equal(before.rects, after.rects)
    np.testing.assert_array_equal(before.scores, after.scores)
    loaded = load_checkpoint(path)
    assert loaded.config == DetectorConfig() and loaded.metadata == {"epoch": 3}


def test_truncated_and_garbage_files_are_reported(tmp_path):
    _, path = _saved(tmp_path)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(CheckpointError, match="corrupted or truncated"):
        Detector.from_checkpoint(path)
    path.write_bytes(b"\x00" * 100)
    with pytest.raises(CheckpointError, match="corrupted or truncated"):
        load_checkpoint(path)


def test_foreign_and_incompatible_files_are_reported(tmp_path):
    path = tmp_path / "other.pt"
    torch.save({"weights": torch.zeros(3)}, path)
    with pytest.raises(CheckpointError, match="not a simgrasp-detector checkpoint"):
        load_checkpoint(path)
    _, good = _saved(tmp_path)
    payload = torch.load(good, weights_only=True)
    torch.save(payload | {"version": 99}, path)
    with pytest.raises(CheckpointError, match="version 99"):
        load_checkpoint(path)
    torch.save(payload | {"config": payload["config"] | {"backbone": "alexnet"}}, path)
    with pytest.raises(CheckpointError, match="incompatible.*valid backbones"):
        load_checkpoint(path)
    torch.save(payload | {"config": payload["config"] | {"k": 6}}, path)
    with pytest.raises(CheckpointError, match="weights do not fit") as refused:
        model_from_checkpoint(load_checkpoint(path), path)
    # One line that counts the mismatches, not the kilobytes of every key torch lists.
    message = str(refused.value)
    assert "\n" not in message and len(message) < 600, message
    assert re.search(r"\d+ of another shape \(first: \S+, \[\d+", message), message
    with pytest.raises(CheckpointError, match="no checkpoint file"):
        load_checkpoint(tmp_path / "missing.pt")


class _CreatesAFile:
    """Unpickling this object would call ``open(path, "w")``: code run by loading a file."""

    def __init__(self, path):
        self.path = str(path)

    def __reduce__(self):
        return (open, (self.path, "w"))


def test_a_checkpoint_whose_unpickling_would_create_a_file_is_refused(tmp_path):
    created = tmp_path / "created_by_unpickling.txt"
    path = tmp_path / "malicious.pt"
    torch.save({"format": "simgrasp-detector", "payload": _CreatesAFile(created)}, path)
    with pytest.raises(
        CheckpointError,
        match=r"not a plain-tensor file: unpickling it would "
        r"call \S*open \(it could run code\), so it was refused",
    ):
        load_checkpoint(path)
    assert not created.exists()


@pytest.mark.parametrize("module", ["os", "posix"])
def test_a_raw_or_blocked_module_pickle_is_refused_as_such_not_as_damage(tmp_path, module):
    # Two hostile files that were once reported as "corrupted or truncated": a raw pickle
    # (not torch's zip) and a torch file calling a function of a module torch blocks.
    import pickle

    created = tmp_path / "created.txt"
    path = tmp_path / "hostile.pt"
    if module == "os":
        path.write_bytes(pickle.dumps(_CreatesAFile(created), protocol=4))
        expected = r"is a raw pickle, not a torch file of plain tensors \(Unsupported operand"
    else:
        torch.save({"payload": _CallsSystem(f"touch {created}")}, path)
        expected = r"not a plain-tensor file: unpickling it would call posix.system"
    with pytest.raises(CheckpointError, match=expected):
        load_checkpoint(path)
    assert not created.exists()


class _CallsSystem:
    def __init__(self, command):
        self.command = command

    def __reduce__(self):
        import os

        return (os.system, (self.command,))
