"""The detector's commands: a small end-to-end run, and bad input as one-line errors (exit 2)."""

import json
import re

import numpy as np
import pytest
import torch

from simgrasp.data import write_bar_dataset
from tests.helpers import run_cli


@pytest.fixture(scope="module")
def bars(tmp_path_factory):
    root = tmp_path_factory.mktemp("bars")
    write_bar_dataset(root, 6, np.random.default_rng(0), num_objects=3)
    return root


def test_train_eval_resume_and_benches(bars, tmp_path, capsys):
    ckpt = tmp_path / "m.pt"
    common = ("--data", bars, "--batch-size", "3", "--threads", "1", "--device", "cpu")
    code, out, _ = run_cli(capsys, "train", *common, "--epochs", "1", "--out", ckpt)
    assert code == 0 and "epoch    0" in out and ckpt.is_file()
    log = [json.loads(line) for line in ckpt.with_suffix(".log.jsonl").read_text().splitlines()]
    assert len(log) == 2 and {"loss", "cls", "reg", "positives", "lr", "match_ms"} <= set(log[0])
    code, out, _ = run_cli(
        capsys, "train", *common, "--epochs", "2", "--out", ckpt, "--resume", ckpt
    )
    assert code == 0 and "epoch    1" in out and "epoch    0" not in out

    code, out, _ = run_cli(
        capsys,
        "eval",
        "--data",
        bars,
        "--checkpoint",
        ckpt,
        "--json",
        tmp_path / "e.json",
        "--device",
        "cpu",
    )
    assert code == 0 and "Table III" in out and "Table IV" in out
    tables = json.loads((tmp_path / "e.json").read_text())["tables"]
    assert set(tables) == {"jaccard", "angle"}

    code, out, _ = run_cli(
        capsys,
        "bench",
        "matching",
        "--generated",
        "8",
        "--batches",
        "2",
        "--k",
        "4",
        "--features",
        "c4",
    )
    assert code == 0 and "k=4" in out and "JM/AM" in out
    code, out, _ = run_cli(
        capsys,
        "bench",
        "detector",
        "--repeats",
        "2",
        "--warmup",
        "1",
        "--device",
        "cpu",
        "--threads",
        "1",
    )
    assert code == 0 and "FPS" in out


def test_cross_validation_writes_per_fold_and_mean(bars, tmp_path, capsys):
    out_dir = tmp_path / "cv"
    code, out, _ = run_cli(
        capsys,
        "cv",
        "--data",
        bars,
        "--split",
        "object",
        "--folds",
        "3",
        "--max-steps",
        "1",
        "--batch-size",
        "4",
        "--out",
        out_dir,
        "--device",
        "cpu",
        "--threads",
        "1",
    )
    assert code == 0 and "mean" in out
    result = json.loads((out_dir / "cv.json").read_text())
    assert len(result["folds"]) == 3 and sum(result["test_images"]) == 6
    assert (out_dir / "fold2.rows.jsonl").is_file()


@pytest.mark.parametrize(
    "argv, message",
    [
        (
            ["train", "--data", "{tmp}/missing", "--out", "{tmp}/m.pt"],
            "dataset folder .* does not exist",
        ),
        (["train", "--data", "{tmp}", "--out", "{tmp}/m.pt"], "no Cornell images"),
        (
            ["train", "--data", "{bars}", "--backbone", "alexnet", "--out", "{tmp}/m.pt"],
            "unknown backbone 'alexnet'; valid backbones: resnet18, resnet50, resnet101, vgg16",
        ),
        (
            ["train", "--data", "{bars}", "--input", "depth", "--out", "{tmp}/m.pt"],
            "valid modes: rgb, rgd",
        ),
        (["eval", "--data", "{bars}", "--checkpoint", "{tmp}/missing.pt"], "no checkpoint file at"),
        (["eval", "--data", "{bars}", "--checkpoint", "{tmp}/bad.pt"], "corrupted or truncated"),
        (
            ["cv", "--data", "{bars}", "--split", "scene", "--out", "{tmp}/cv"],
            "valid splits: image, object",
        ),
        (
            ["cv", "--data", "{bars}", "--split", "object", "--folds", "9", "--out", "{tmp}/cv"],
            "cannot split 3 objects into 9 folds",
        ),
        (["bench", "detector", "--backbone", "resnet9"], "valid backbones"),
        # outputs are checked before the evaluation or training runs
        (
            ["eval", "--data", "{bars}", "--checkpoint", "{tmp}/bad.pt", "--json", "{tmp}"],
            "--json .* is a folder; give a file name",
        ),
        (
            [
                "eval",
                "--data",
                "{bars}",
                "--checkpoint",
                "{tmp}/bad.pt",
                "--rows",
                "{tmp}/bad.pt/r",
            ],
            "--rows .*bad.pt is a file, not a folder",
        ),
        (["train", "--data", "{bars}", "--out", "/proc/simgrasp/m.pt"], "--out .* cannot write"),
        (
            ["export", "--checkpoint", "{tmp}/bad.pt", "--out", "{tmp}/bad.pt/x.pt"],
            "--out .*bad.pt is a file, not a folder",
        ),
        (["train", "--data", "{bars}", "--threads", "0", "--out", "{tmp}/m.pt"], "at least 1"),
    ],
)
def test_bad_input_is_a_one_line_error(bars, tmp_path, capsys, argv, message):
    (tmp_path / "bad.pt").write_bytes(b"PK\x03\x04 not really a zip")
    argv = [a.format(tmp=tmp_path, bars=bars) for a in argv]
    code, _, err = run_cli(capsys, *argv)
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert re.search(message, err), err


@pytest.mark.skipif(torch.cuda.is_available(), reason="checks the no-CUDA message")
def test_cuda_without_a_gpu_is_a_user_error(capsys):
    code, _, err = run_cli(capsys, "bench", "detector", "--device", "cuda")
    assert code == 2 and "no CUDA device is available; use --device cpu" in err


def test_images_option_selects_listed_ids(bars, tmp_path, capsys):
    from simgrasp.cli.detector_commands import selected_indices
    from simgrasp.data.cornell import CornellDataset
    from simgrasp.errors import UserError

    dataset = CornellDataset(bars)
    chosen = list(dataset.image_ids[1:4])
    listing = tmp_path / "gen.json"
    listing.write_text(json.dumps({"splits": {"train_images": chosen}}))
    indices = selected_indices(dataset, f"{listing}:splits.train_images")
    assert [dataset.image_ids[i] for i in indices] == chosen
    with pytest.raises(UserError, match="no key"):
        selected_indices(dataset, f"{listing}:splits.nothing")
    listing.write_text(json.dumps([99999]))
    with pytest.raises(UserError, match="not in the dataset"):
        selected_indices(dataset, str(listing))
    # eval on the subset reports that many images
    ckpt = tmp_path / "m.pt"
    common = ("--data", bars, "--threads", "1", "--device", "cpu")
    assert (
        run_cli(capsys, "train", *common, "--epochs", "1", "--batch-size", "3", "--out", ckpt)[0]
        == 0
    )
    listing.write_text(json.dumps(chosen))
    code, out, _ = run_cli(capsys, "eval", *common, "--checkpoint", ckpt, "--images", listing)
    assert code == 0 and "3 images of" in out


def test_init_starts_a_new_run_from_a_checkpoints_weights(bars, tmp_path, capsys):
    from simgrasp.detectors.oriented_anchor.checkpoint import load_checkpoint

    source, copy, tuned = tmp_path / "source.pt", tmp_path / "copy.pt", tmp_path / "tuned.pt"
    common = ("--data", bars, "--batch-size", "3", "--threads", "1", "--device", "cpu")
    assert run_cli(capsys, "train", *common, "--epochs", "2", "--out", source)[0] == 0
    # no step taken: the new run's weights are the source's, and it starts at epoch 0
    code, _, _ = run_cli(
        capsys, "train", *common, "--init", source, "--max-steps", "0", "--out", copy
    )
    assert code == 0
    before, after = load_checkpoint(source), load_checkpoint(copy)
    assert after.metadata["epoch"] == 0 and after.metadata["init"] == str(source)
    for name, tensor in before.model_state.items():
        torch.testing.assert_close(after.model_state[name], tensor, rtol=0, atol=0)
    # one epoch: a fresh schedule (step 0 at the initial learning rate), weights move
    code, out, _ = run_cli(
        capsys, "train", *common, "--init", source, "--epochs", "1", "--out", tuned
    )
    assert code == 0 and "epoch    0" in out
    log = [json.loads(line) for line in tuned.with_suffix(".log.jsonl").read_text().splitlines()]
    assert log[0]["step"] == 0 and log[0]["lr"] == pytest.approx(0.002)
    moved = load_checkpoint(tuned).model_state
    assert any(not torch.equal(moved[n], t) for n, t in before.model_state.items())
    # --init with --resume, or with another model, is a one-line error
    code, _, err = run_cli(
        capsys, "train", *common, "--init", source, "--resume", source, "--out", tuned
    )
    assert code == 2 and "not both" in err
    code, _, err = run_cli(capsys, "train", *common, "--init", source, "--k", "6", "--out", tuned)
    assert code == 2 and "cannot start from" in err and "Traceback" not in err


def test_resume_takes_the_model_from_the_checkpoint(bars, tmp_path, capsys):
    """A run of a non-default network resumes with no model options; one that names another
    network is refused with a message, not a traceback."""
    from simgrasp.detectors.oriented_anchor.checkpoint import load_checkpoint

    ckpt = tmp_path / "k6.pt"
    common = ("--data", bars, "--batch-size", "3", "--threads", "1", "--device", "cpu")
    first = ("--k", "6", "--feature", "c5", "--epochs", "1")
    assert run_cli(capsys, "train", *common, *first, "--out", ckpt)[0] == 0
    code, out, _ = run_cli(
        capsys, "train", *common, "--epochs", "2", "--resume", ckpt, "--out", ckpt
    )
    resumed = load_checkpoint(ckpt)
    assert code == 0 and "c5 k=6" in out and "epoch    1" in out
    assert (resumed.config.k, resumed.config.feature, resumed.metadata["epoch"]) == (6, "c5", 2)
    code, _, err = run_cli(capsys, "train", *common, "--k", "4", "--resume", ckpt, "--out", ckpt)
    assert code == 2 and "cannot resume from" in err and "Traceback" not in err


def test_init_may_change_the_input_mode_only(bars, tmp_path, capsys):
    """An RGB run starts from an RGD detector's weights (the paper's RGD models start from
    ImageNet's RGB ones): the same tensors, the new run's own input mode and schedule."""
    from simgrasp.detectors.oriented_anchor.checkpoint import load_checkpoint

    source, rgb = tmp_path / "rgd.pt", tmp_path / "rgb.pt"
    common = ("--data", bars, "--batch-size", "3", "--threads", "1", "--device", "cpu")
    assert run_cli(capsys, "train", *common, "--epochs", "1", "--out", source)[0] == 0

    def train_rgb_from_source(*schedule: str) -> int:
        args = (*common, "--input", "rgb", "--init", source, *schedule, "--out", rgb)
        return run_cli(capsys, "train", *args)[0]

    assert train_rgb_from_source("--epochs", "1", "--max-steps", "1") == 0
    started = load_checkpoint(rgb)
    assert started.config.input_mode == "rgb" and load_checkpoint(source).config.input_mode == "rgd"
    log = [json.loads(line) for line in rgb.with_suffix(".log.jsonl").read_text().splitlines()]
    assert log[0]["lr"] == pytest.approx(0.001)  # the RGB schedule, not the source's
    assert train_rgb_from_source("--max-steps", "0") == 0
    for name, tensor in load_checkpoint(source).model_state.items():
        torch.testing.assert_close(load_checkpoint(rgb).model_state[name], tensor, rtol=0, atol=0)
    # another network is still refused, and so is resuming across input modes
    code, _, err = run_cli(
        capsys,
        "train",
        *common,
        "--input",
        "rgb",
        "--init",
        source,
        "--feature",
        "c5",
        "--out",
        rgb,
    )
    assert code == 2 and "cannot start from" in err and "Traceback" not in err
    code, _, err = run_cli(
        capsys, "train", *common, "--input", "rgb", "--resume", source, "--out", rgb
    )
    assert code == 2 and "cannot resume from" in err


def test_export_writes_a_half_precision_copy_that_detects_as_the_original(bars, tmp_path, capsys):
    from simgrasp.data.cornell import CornellDataset
    from simgrasp.detectors.oriented_anchor.checkpoint import load_checkpoint
    from simgrasp.detectors.oriented_anchor.inference import Detector

    trained, shipped = tmp_path / "m.pt", tmp_path / "m16.pt"
    common = ("--data", bars, "--batch-size", "3", "--threads", "1", "--device", "cpu")
    assert run_cli(capsys, "train", *common, "--epochs", "1", "--out", trained)[0] == 0
    code, out, _ = run_cli(capsys, "export", "--checkpoint", trained, "--out", shipped, "--fp16")
    assert code == 0 and "float16" in out
    exported = load_checkpoint(shipped)
    assert exported.training_state is None and exported.metadata["exported"] == {"fp16": True}
    floats = [t for t in exported.model_state.values() if t.is_floating_point()]
    assert floats and all(t.dtype == torch.float16 for t in floats)
    assert shipped.stat().st_size < 0.6 * trained.stat().st_size  # no momentum, half the bytes
    sample = CornellDataset(bars)[0]
    full, half = (
        Detector.from_checkpoint(path, "cpu").detect(sample.rgb, sample.depth_m)
        for path in (trained, shipped)
    )
    np.testing.assert_allclose(half.rects[0], full.rects[0], atol=0.5)  # top-1: 0.5 px / deg
    assert half.scores[0] == pytest.approx(full.scores[0], abs=0.01)
    # bad input: a missing file, or overwriting the original, is a one-line error
    code, _, err = run_cli(capsys, "export", "--checkpoint", tmp_path / "no.pt", "--out", shipped)
    assert code == 2 and "Traceback" not in err
    code, _, err = run_cli(capsys, "export", "--checkpoint", trained, "--out", trained)
    assert code == 2 and "must differ" in err
