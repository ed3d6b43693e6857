"""Labels where a detector is confident: each detection is executed in its image's scene as
`eval --simulate` executes a top-1, the one the benchmark's selection picks first, and added
after the stored labels to cpos when it held, to cneg when not; a re-run resumes, other
settings are refused, and the shipped detector's first detection is the one a benchmark
trial executes."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from simgrasp.cli.main import build_parser, main
from simgrasp.data.cornell import CornellDataset, read_rectangles, sample_stem
from simgrasp.datagen.detection_labels import RECORD_FILE, label_detections, selection_first
from simgrasp.datagen.label_verification import VerificationConfig
from simgrasp.datagen.rectangle_trials import simulate_rectangles
from simgrasp.datagen.sim_dataset import (
    IMAGES_DIR,
    ClutterImages,
    DatasetConfig,
    generate_dataset,
)
from simgrasp.errors import UserError
from simgrasp.grasp.rectangle import Detections
from simgrasp.grasp.selection import select_grasp
from simgrasp.policies.learned import LearnedPolicy
from simgrasp.policies.registry import load_checkpoint_policy
from simgrasp.resources import shipped_dir

build_parser()  # torch before any EGL context (see test_sim_dataset)

pytestmark = pytest.mark.sim

SEED, IMAGES = 11, 3
#: Three images of 3 training objects, about half of them clutter scenes.
TINY = dataclasses.replace(
    DatasetConfig(),
    n_objects=3,
    verification=VerificationConfig(max_candidates=6),
    clutter=ClutterImages(0.5),
)
#: Two opposite image corners: bare table, so a grasp there closes on nothing [px, deg].
ON_THE_TABLE = np.array([300.0, 300.0, 40.0, 16.0, 0.0])
FAR_CORNER = np.array([20.0, 20.0, 40.0, 16.0, 0.0])
DEFAULT_CHECKPOINT = shipped_dir("policies") / "default.pt"


def _quiet(line: str) -> None:
    del line


@pytest.fixture(scope="module")
def dataset(tmp_path_factory) -> tuple[Path, dict]:
    out = tmp_path_factory.mktemp("tiny")
    return out, generate_dataset(out, IMAGES, SEED, 1, TINY, log=_quiet)


class StoredThenTable:
    """A stand-in detector (the detector is not what is tested): a rectangle on the bare
    table scored 0.95, the image's first stored positive label 0.9, and a rectangle in the
    opposite corner 0.6. The paper's selection picks the label: the estimated centre is
    midway between the corners, and the label lies inside the square they span."""

    def __init__(self, images_dir: Path) -> None:
        self.images_dir = images_dir
        self.calls = 0

    def detect(self, rgb: np.ndarray, depth_m: np.ndarray | None) -> Detections:
        del rgb, depth_m
        stem = sample_stem(self.calls)  # images are detected in ascending order
        self.calls += 1
        positives = read_rectangles(self.images_dir / f"{stem}cpos.txt")
        return Detections(
            np.stack([ON_THE_TABLE, positives[0], FAR_CORNER]), np.array([0.95, 0.9, 0.6])
        )


def _rects(path: Path) -> np.ndarray:
    return read_rectangles(path)


def test_each_detection_is_executed_in_its_scene_and_added_after_the_stored_labels(
    dataset, tmp_path
):
    folder, record = dataset
    assert set(record["totals"]["clutter_images"].values()) != {0}  # a clutter image is there
    source = folder / IMAGES_DIR
    out = tmp_path / "labelled"
    detector = StoredThenTable(source)
    result = label_detections(
        folder, list(range(IMAGES)), DEFAULT_CHECKPOINT, detector, 2, out, log=_quiet
    )
    assert detector.calls == IMAGES
    infos = [json.loads(line) for line in (out / "images.jsonl").read_text().splitlines()]
    assert [info["image_id"] for info in infos] == list(range(IMAGES))
    for k, info in enumerate(infos):
        stem = sample_stem(k)
        positives = _rects(source / f"{stem}cpos.txt")
        negatives = _rects(source / f"{stem}cneg.txt")
        executed = info["detections"]
        # the selection's pick first, then the best-scored; two of three kept
        assert [d["score"] for d in executed] == [0.9, 0.95]
        assert [d["selected"] for d in executed] == [True, False]
        np.testing.assert_allclose(executed[0]["rect"], positives[0], atol=1e-4)
        np.testing.assert_allclose(executed[1]["rect"], ON_THE_TABLE, atol=1e-4)
        # each outcome is the one eval --simulate gives that rectangle in that image
        for detection in executed:
            alone = simulate_rectangles(folder, {k: tuple(detection["rect"])}, log=_quiet)[0]
            assert detection["holds"] == alone["holds"]
            assert detection["failure"] == alone["failure"]
            assert detection.get("target") == alone.get("target")
        assert executed[1]["holds"] is False
        assert executed[1]["failure"] in {"empty_grasp", "collision", "no_depth"}
        held = np.array([d["holds"] for d in executed])
        rects = np.array([d["rect"] for d in executed])
        # the stored labels first, verbatim, then the detections by outcome
        for kind, stored, added in (
            ("cpos", positives, rects[held]),
            ("cneg", negatives, rects[~held]),
        ):
            text = (out / IMAGES_DIR / f"{stem}{kind}.txt").read_text()
            assert text.startswith((source / f"{stem}{kind}.txt").read_text())
            np.testing.assert_allclose(
                _rects(out / IMAGES_DIR / f"{stem}{kind}.txt"),
                np.concatenate([stored, added]),
                atol=1e-3,
            )
        assert info["n_cpos_stored"] == len(positives) and info["n_cneg_stored"] == len(negatives)
        for suffix in ("r.png", "d.tiff"):
            copy = out / IMAGES_DIR / f"{stem}{suffix}"
            assert copy.read_bytes() == (source / f"{stem}{suffix}").read_bytes()
    totals = result["totals"]
    assert totals["images"] == IMAGES and totals["detections"] == 2 * IMAGES
    assert totals["held"] == sum(d["holds"] for i in infos for d in i["detections"])
    assert totals["selected"] == IMAGES
    assert totals["selected_held"] == sum(i["detections"][0]["holds"] for i in infos)
    assert sum(totals["failures"].values()) == totals["detections"] - totals["held"]
    n_clutter = sum("+" in info["object"] for info in infos)
    assert totals["clutter"]["images"] == n_clutter and 0 < n_clutter < IMAGES
    for key in ("images", "detections", "held", "selected", "selected_held"):
        assert totals["clutter"][key] + totals["one_object"][key] == totals[key]

    # a re-run finds every image done and writes the same labels, also through a view of
    # the dataset whose generation.json grew (as an unfinished dataset's does) but whose
    # settings did not
    view = tmp_path / "view"
    view.mkdir()
    for part in ("images", "objects"):
        (view / part).symlink_to(folder / part)
    generation = json.loads((folder / "generation.json").read_text())
    (view / "generation.json").write_text(json.dumps({**generation, "note": "grown"}))
    lines: list[str] = []
    again = label_detections(
        view,
        list(range(IMAGES)),
        DEFAULT_CHECKPOINT,
        StoredThenTable(source),
        2,
        out,
        log=lines.append,
    )
    assert f"label-detections: {IMAGES} images already done, 0 to go" in lines
    assert again["totals"] == totals
    # other images into the same folder: the done ones are kept, the record lists the new list
    more = label_detections(
        folder, [0, 2], DEFAULT_CHECKPOINT, StoredThenTable(source), 2, out, log=lines.append
    )
    assert "label-detections: 2 images already done, 0 to go" in lines
    assert more["images"] == [0, 2] and more["totals"]["images"] == 2
    with pytest.raises(UserError, match="other settings or weights"):
        label_detections(
            folder,
            list(range(IMAGES)),
            DEFAULT_CHECKPOINT,
            StoredThenTable(source),
            1,
            out,
            log=_quiet,
        )


def _command(folder: Path, listed: Path, checkpoint: Path, out: Path) -> list[str]:
    """``simgrasp label-detections`` of the images listed in ``listed``."""
    return [
        "label-detections",
        "--data",
        str(folder),
        "--images",
        str(listed),
        "--checkpoint",
        str(checkpoint),
        "--out",
        str(out),
    ]


def test_the_shipped_detector_s_first_detection_is_the_one_a_trial_executes(dataset, tmp_path):
    folder, _ = dataset
    listed = tmp_path / "images.json"
    listed.write_text(json.dumps([0, 2]))
    out, rows = tmp_path / "labelled", tmp_path / "rows.jsonl"
    assert main([*_command(folder, listed, DEFAULT_CHECKPOINT, out), "--top", "3"]) == 0
    eval_args = ["eval", "--data", str(folder / IMAGES_DIR), "--images", str(listed)]
    assert main([*eval_args, "--checkpoint", str(DEFAULT_CHECKPOINT), "--rows", str(rows)]) == 0
    top1 = {r["image_id"]: r for r in map(json.loads, rows.read_text().splitlines())}
    record = json.loads((out / RECORD_FILE).read_text())
    assert record["images"] == [0, 2] and record["top"] == 3
    images = CornellDataset(folder / IMAGES_DIR)
    policy = load_checkpoint_policy(DEFAULT_CHECKPOINT)
    assert isinstance(policy, LearnedPolicy)
    for image_id in (0, 2):
        info = json.loads((out / IMAGES_DIR / f"{sample_stem(image_id)}info.json").read_text())
        executed = info["detections"]
        scores = [d["score"] for d in executed]
        assert 1 <= len(scores) <= 3 and scores[1:] == sorted(scores[1:], reverse=True)
        assert len(scores) == 1 or all(s > 0.5 for s in scores)  # those a policy returns
        # first the rectangle a trial's selection takes from the policy's detections
        sample = images[images.image_ids.index(image_id)]
        found = policy.detector.detect(sample.rgb, sample.depth_m)
        chosen = select_grasp(found.rects, found.scores)
        assert executed[0]["selected"] is (chosen is not None)
        if chosen is not None:
            np.testing.assert_allclose(executed[0]["rect"], found.rects[chosen], atol=1e-3)
        # and the evaluated top-1 is that pick or the next
        assert any(
            np.allclose(d["rect"], top1[image_id]["prediction"], atol=1e-3) for d in executed[:2]
        )
    # the labelled folder is a training set as it stands
    assert (
        main(["eval", "--data", str(out / IMAGES_DIR), "--checkpoint", str(DEFAULT_CHECKPOINT)])
        == 0
    )


def test_a_file_that_is_no_checkpoint_is_exit_2(dataset, tmp_path, capsys):
    folder, _ = dataset
    not_a_checkpoint = tmp_path / "model.pt"
    not_a_checkpoint.write_text("not weights")
    listed = tmp_path / "images.json"
    listed.write_text("[0]")
    code = main(_command(folder, listed, not_a_checkpoint, tmp_path / "out"))
    assert code == 2
    assert "model.pt" in capsys.readouterr().err


def test_without_a_score_above_the_threshold_the_order_is_by_score_alone():
    rects = np.array([[10.0, 10, 20, 8, 0], [200, 200, 20, 8, 0], [100, 100, 20, 8, 0]])
    none_passes = selection_first(Detections(rects, np.array([0.3, 0.5, 0.2])), 2)
    assert none_passes.selected is False
    np.testing.assert_array_equal(none_passes.scores, [0.5, 0.3])
    # all pass: the one nearest the centre of their centres' box, (105, 105), comes first
    picked = selection_first(Detections(rects, np.array([0.9, 0.8, 0.7])), 3)
    assert picked.selected is True
    np.testing.assert_array_equal(picked.scores, [0.7, 0.9, 0.8])
    np.testing.assert_array_equal(picked.rects[0], rects[2])
