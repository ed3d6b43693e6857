"""``simgrasp table2``, the paper's Table II ablation: equal budgets, one row per variant and
test split, resuming, and refused outputs; on generated bars with a few training steps."""

import json

import numpy as np
import pytest

from simgrasp.data import write_bar_dataset
from simgrasp.detectors.oriented_anchor.config import DetectorConfig
from simgrasp.detectors.oriented_anchor.training import TrainConfig
from simgrasp.errors import UserError
from simgrasp.experiments.ablation import (
    BASE,
    ONE_FACTOR,
    PAPER_ROWS,
    Ablation,
    Budget,
    HeldOutSplit,
    equal_schedule,
    parse_variants,
    read_log,
    run_ablation,
)
from tests.helpers import run_cli

STEPS, BATCH = 2, 4


@pytest.fixture(scope="module")
def bars(tmp_path_factory):
    """16 bar images: 8 to train on, 4 held-out images, 4 of held-out objects."""
    root = tmp_path_factory.mktemp("bars")
    dataset = write_bar_dataset(root, 16, np.random.default_rng(0), num_objects=8)
    ids = list(dataset.image_ids)
    splits = {"train_images": ids[:8], "image_test_images": ids[8:12]}
    splits["object_test_images"] = ids[12:]
    (root / "generation.json").write_text(json.dumps({"splits": splits}))
    return root


def _argv(bars, out, *extra):
    split = f"{bars}/generation.json:splits"
    return [
        "table2", "--data", bars, "--images", f"{split}.train_images",
        "--test", f"image={split}.image_test_images",
        "--test", f"object={split}.object_test_images",
        "--out", out, "--steps", STEPS, "--batch-size", BATCH,
        "--threads", "1", "--device", "cpu", *extra,
    ]  # fmt: skip


def _mtimes(out):
    return {p.name: p.stat().st_mtime_ns for p in sorted(out.iterdir()) if p.suffix != ".md"}


def test_table2_one_row_per_variant_equal_budgets(bars, tmp_path, capsys):
    out = tmp_path / "t2"
    code, stdout, stderr = run_cli(capsys, *_argv(bars, out, "--variants", "base,rgb-c4-k4"))
    assert code == 0, stderr
    result = json.loads((out / "table2.json").read_text())
    variants = result["variants"]
    assert list(variants) == ["rgd-c4-k4", "rgb-c4-k4"]
    assert result["budget"] == {
        "steps": STEPS, "batch_size": BATCH, "train_images": 8, "steps_per_epoch": 2,
        "epochs": 1.0,
    }  # fmt: skip
    assert result["tests"] == {"image": 4, "object": 4}
    base, rgb = variants["rgd-c4-k4"], variants["rgb-c4-k4"]
    assert base["differs_from_base"] == {}
    assert rgb["differs_from_base"] == {"input_mode": "rgb"}
    changed = {k for k in base["config"] if base["config"][k] != rgb["config"][k]}
    assert changed == {"input_mode"}
    assert base["schedule"] == rgb["schedule"] == {"learning_rate": 0.002, "lr_decay": 0.0002}
    for name, row in variants.items():
        log = read_log(out / f"{name}.log.jsonl")
        assert [r["step"] for r in log] == list(range(STEPS)), name  # the same budget
        assert all(r["step_ms"] > 0 for r in log)
        assert row["budget_steps"] == row["training"]["steps"] == STEPS
        assert row["training"]["train_s"] > 0 and row["training"]["final_loss"] > 0
        assert set(row["tests"]) == {"image", "object"}
        for split in ("image", "object"):
            assert row["tests"][split]["images"] == 4
            assert set(row["tests"][split]["tables"]) == {"jaccard", "angle"}
            assert len((out / f"{name}.{split}.rows.jsonl").read_text().splitlines()) == 4
    table = (out / "table2.md").read_text()
    rows = [line for line in table.splitlines() if line.startswith("| rg")]
    assert [r.split(" | ")[0] for r in rows] == ["| rgd-c4-k4", "| rgb-c4-k4"]
    assert "image J>0.25 (%)" in table and "object angle<10° (%)" in table
    assert f"{STEPS} steps" in table and "machine:" in table and "revision:" in table
    assert "[1/2] rgd-c4-k4" in stderr and "[2/2] rgb-c4-k4" in stderr
    assert "epoch    0" in stdout  # training progress as `train` prints it


def test_table2_resume_trains_only_what_is_missing(bars, tmp_path, capsys):
    out = tmp_path / "t2"
    code, _, stderr = run_cli(capsys, *_argv(bars, out, "--variants", "base"))
    assert code == 0, stderr
    before = _mtimes(out)

    # An interrupted run: the base is done, the C5 variant is missing.
    code, _, stderr = run_cli(capsys, *_argv(bars, out, "--variants", "base,rgd-c5-k4", "--resume"))
    assert code == 0, stderr
    assert "rgd-c5-k4: training" in stderr and "rgd-c4-k4: training" not in stderr
    after = _mtimes(out)
    for name in ("rgd-c4-k4.pt", "rgd-c4-k4.log.jsonl", "rgd-c4-k4.image.rows.jsonl"):
        assert after[name] == before[name], name
    assert len(read_log(out / "rgd-c5-k4.log.jsonl")) == STEPS
    variants = json.loads((out / "table2.json").read_text())["variants"]
    assert variants["rgd-c5-k4"]["differs_from_base"] == {"feature": "c5"}

    # A complete run resumed: nothing is trained or evaluated again.
    code, _, stderr = run_cli(capsys, *_argv(bars, out, "--variants", "base,rgd-c5-k4", "--resume"))
    assert code == 0 and "training" not in stderr
    assert {k: v for k, v in _mtimes(out).items() if k != "table2.json"} == {
        k: v for k, v in after.items() if k != "table2.json"
    }

    # Without --resume the outputs are refused in one line, before any work.
    code, stdout, stderr = run_cli(capsys, *_argv(bars, out, "--variants", "base"))
    assert code == 2 and stdout == ""
    assert len(stderr.strip().splitlines()) == 1 and "--resume" in stderr
    # Resuming with other settings is refused too: the budgets would differ.
    code, _, stderr = run_cli(
        capsys, *_argv(bars, out, "--variants", "base", "--resume", "--seed", "1")
    )
    assert code == 2 and "differ in seed" in stderr


class _Stop(Exception):
    pass


def _stop_at_epoch(epoch):
    def progress(row):
        if row["epoch"] == epoch:
            raise _Stop

    return progress


def test_half_trained_variant_continues_from_its_checkpoint(bars, tmp_path):
    """A run stopped after its epoch-1 checkpoint (4 of 6 steps logged) resumes at step 4:
    every step logged once, and the losses of the uninterrupted run."""
    from simgrasp.data.cornell import CornellDataset

    dataset = CornellDataset(bars)
    train_indices, tests = list(range(8)), [HeldOutSplit("image", (8, 9))]
    budget = Budget.from_epochs(3, BATCH, 8)  # 6 steps, a checkpoint per epoch
    base = DetectorConfig()
    config = budget.train_config(TrainConfig(checkpoint_every_epochs=1))
    ablation = Ablation(parse_variants(BASE), base, equal_schedule(config, base), budget)

    run_ablation(dataset, train_indices, tests, ablation, tmp_path / "whole")
    with pytest.raises(_Stop):  # epoch 2's steps are logged, its checkpoint is not written
        run_ablation(
            dataset, train_indices, tests, ablation, tmp_path / "cut", progress=_stop_at_epoch(2)
        )
    assert len(read_log(tmp_path / "cut" / f"{BASE}.log.jsonl")) == 6
    lines = []
    result = run_ablation(
        dataset, train_indices, tests, ablation, tmp_path / "cut", resume=True, report=lines.append
    )
    assert f"{BASE}: resuming at step 4 of 6" in lines
    resumed = read_log(tmp_path / "cut" / f"{BASE}.log.jsonl")
    whole = read_log(tmp_path / "whole" / f"{BASE}.log.jsonl")
    assert [r["step"] for r in resumed] == list(range(6))
    np.testing.assert_allclose([r["loss"] for r in resumed], [r["loss"] for r in whole])
    assert result["variants"][BASE]["training"]["steps"] == 6


def test_variant_lists_and_budgets():
    assert [v.name for v in parse_variants("default")] == list(ONE_FACTOR)
    assert [v.name for v in parse_variants("paper")] == list(PAPER_ROWS)
    assert [v.name for v in parse_variants("base,rgd-c4-k4,rgb-c5-k6")] == [BASE, "rgb-c5-k6"]
    for bad in ("rgbd-c4-k4", "rgd-c4", "", "rgd-c3-k4"):
        with pytest.raises(UserError):
            variants = parse_variants(bad)
            Ablation(variants, DetectorConfig(), TrainConfig(), Budget(1, 1, 1))
    budget = Budget.from_epochs(10, 16, 1193)
    assert (budget.steps, budget.steps_per_epoch) == (750, 75)
    config = budget.train_config(TrainConfig())
    assert (config.epochs, config.max_steps, config.batch_size) == (10, 750, 16)
    assert Budget(100, 16, 1193).train_config(TrainConfig()).epochs == 2
    pinned = equal_schedule(TrainConfig(), DetectorConfig())
    assert pinned.schedule("rgb") == pinned.schedule("rgd") == (0.002, 0.0002)


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (("--variants", "rgb-c9-k4"), "unknown feature"),
        (("--test", "image"), "NAME=FILE"),
        (("--lr-per-input", "--lr", "0.01"), "not both"),
    ],
)
def test_table2_bad_options_are_one_line_errors(bars, tmp_path, capsys, extra, message):
    code, _, stderr = run_cli(capsys, *_argv(bars, tmp_path / "t2", *extra))
    assert code == 2 and message in stderr and len(stderr.strip().splitlines()) == 1
    assert not (tmp_path / "t2").exists()


def test_a_checkpoint_written_before_the_time_budget_option_still_resumes(tmp_path):
    """Checkpoints whose recorded training settings predate ``max_minutes`` (results/table2's)
    pass the resume check; a changed setting that alters steps is still refused."""
    from dataclasses import asdict

    from simgrasp.detectors.oriented_anchor.checkpoint import Checkpoint
    from simgrasp.experiments.ablation import _check_checkpoint

    budget = Budget.from_epochs(3, BATCH, 8)
    base = DetectorConfig()
    config = budget.train_config(TrainConfig(checkpoint_every_epochs=1))
    ablation = Ablation(parse_variants(BASE), base, equal_schedule(config, base), budget)
    recorded = asdict(ablation.train_config)
    del recorded["max_minutes"]
    metadata = {"train_config": recorded, "step": 4, "num_train_images": 8, "data": str(tmp_path)}
    path = tmp_path / "old.pt"
    assert _check_checkpoint(path, Checkpoint(base, {}, metadata), base, ablation, tmp_path) == 4
    changed = dict(metadata, train_config=dict(recorded, batch_size=BATCH + 1))
    with pytest.raises(UserError, match="differ in batch_size"):
        _check_checkpoint(path, Checkpoint(base, {}, changed), base, ablation, tmp_path)
