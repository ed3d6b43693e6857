"""Rectangles executed in a simulated dataset's scenes: the labels that held when verified
hold when lifted as a trial lifts them, a grasp beside the object fails, and `eval
--simulate` reports it against the rectangle metric."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from simgrasp.cli.main import build_parser, main
from simgrasp.data.cornell import read_rectangles, sample_stem
from simgrasp.datagen.label_verification import VerificationConfig
from simgrasp.datagen.rectangle_trials import simulate_rectangles
from simgrasp.datagen.sim_dataset import IMAGES_DIR, DatasetConfig, generate_dataset
from simgrasp.detectors.common.evaluation import evaluation_row, simulated_summary
from simgrasp.errors import UserError
from simgrasp.resources import shipped_dir

build_parser()  # torch before any EGL context (see test_sim_dataset)

pytestmark = pytest.mark.sim

SEED, IMAGES = 3, 4
TINY = dataclasses.replace(
    DatasetConfig(), n_objects=2, verification=VerificationConfig(max_candidates=8)
)
DEFAULT_CHECKPOINT = shipped_dir("policies") / "default.pt"


def _quiet(line: str) -> None:
    del line


@pytest.fixture(scope="module")
def dataset(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("tiny")
    generate_dataset(out, IMAGES, SEED, 1, TINY, log=_quiet)
    return out


def _labels(dataset: Path, kind: str) -> list[tuple[int, np.ndarray]]:
    return [
        (i, rect)
        for i in range(IMAGES)
        for rect in read_rectangles(dataset / IMAGES_DIR / f"{sample_stem(i)}{kind}.txt")
    ]


def _outcomes(dataset: Path, labels: list[tuple[int, np.ndarray]]) -> list[dict]:
    return [simulate_rectangles(dataset, {i: tuple(r)}, log=_quiet)[0] for i, r in labels]


def test_verified_labels_hold_when_lifted_as_a_trial_lifts_them(dataset):
    positives, negatives = _labels(dataset, "cpos"), _labels(dataset, "cneg")
    assert len(positives) >= 10
    held = [o["holds"] for o in _outcomes(dataset, positives)]
    assert np.mean(held) >= 0.8  # 28 of 29 (before the lifting fix: 18)
    if negatives:
        assert np.mean([o["holds"] for o in _outcomes(dataset, negatives)]) <= 0.5


def test_a_rectangle_beside_the_object_fails_and_the_outcome_is_repeatable(dataset):
    beside = {0: (300.0, 300.0, 40.0, 16.0, 0.0)}  # an image corner: bare table
    first = simulate_rectangles(dataset, beside, log=_quiet)
    assert first == simulate_rectangles(dataset, beside, log=_quiet)
    assert first[0]["holds"] is False
    assert first[0]["failure"] in {"empty_grasp", "collision"}


def test_an_image_outside_the_dataset_is_refused(dataset):
    with pytest.raises(UserError, match="not in the dataset"):
        simulate_rectangles(dataset, {IMAGES + 5: (10.0, 10.0, 10.0, 10.0, 0.0)}, log=_quiet)


def test_the_summary_counts_coverage_and_precision():
    label = np.array([[50.0, 50.0, 40.0, 16.0, 0.0]])
    hit = np.array([50.0, 50.0, 40.0, 16.0, 5.0])
    miss = np.array([150.0, 50.0, 40.0, 16.0, 0.0])
    rows = [
        evaluation_row(0, hit, 0.9, label),  # correct, holds
        evaluation_row(1, miss, 0.9, label),  # wrong, holds: a label the labels miss
        evaluation_row(2, hit, 0.9, label),  # correct, fails
        evaluation_row(3, miss, 0.9, np.zeros((0, 5))),  # unscored, holds
    ]
    summary = simulated_summary(rows, {0: True, 1: True, 2: False, 3: True})
    assert summary["held"] == 3 and summary["top1_holds"] == pytest.approx(0.75)
    assert summary["scored_held"] == 2 and summary["label_coverage"] == pytest.approx(0.5)
    assert summary["correct"] == 2 and summary["label_precision"] == pytest.approx(0.5)


@pytest.mark.parametrize(
    "family, checkpoint",
    [([], DEFAULT_CHECKPOINT), (["ggcnn"], shipped_dir("policies") / "ggcnn.pt")],
    ids=["oriented-anchor", "ggcnn"],
)
def test_eval_simulate_adds_the_trials_to_the_rows_and_the_json(
    dataset, tmp_path, capsys, family, checkpoint
):
    """Either family's ``eval --simulate``: each top-1 executed in its image's scene."""
    rows_path, json_path = tmp_path / "rows.jsonl", tmp_path / "eval.json"
    code = main(
        [
            *family,
            "eval",
            "--data",
            str(dataset / IMAGES_DIR),
            "--checkpoint",
            str(checkpoint),
            "--simulate",
            str(dataset),
            "--rows",
            str(rows_path),
            "--json",
            str(json_path),
        ]
    )
    assert code == 0
    assert "simulated top-1:" in capsys.readouterr().out
    rows = [json.loads(line) for line in rows_path.read_text().splitlines()]
    again = simulate_rectangles(dataset, {r["image_id"]: r["prediction"] for r in rows}, log=_quiet)
    assert [r["holds"] for r in rows] == [t["holds"] for t in again]
    simulated = json.loads(json_path.read_text())["simulated"]
    assert simulated["images"] == IMAGES and simulated["held"] == sum(r["holds"] for r in rows)
