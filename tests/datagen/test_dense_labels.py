"""Relabelling a dataset's images with more verified candidates: the stored labels are
re-derived by simulating them again, the images are the dataset's, bad input is refused."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from simgrasp.cli.dataset_commands import RELABEL_EXECUTIONS
from simgrasp.cli.main import build_parser, main
from simgrasp.data.cornell import CornellDataset, read_rectangles, sample_stem, write_rectangles
from simgrasp.datagen.dense_labels import (
    EXECUTIONS,
    RELABEL_FILE,
    relabel_dataset,
    stored_outcomes,
)
from simgrasp.datagen.label_verification import VerificationConfig, draw_candidates
from simgrasp.datagen.rectangle_trials import simulate_rectangles
from simgrasp.datagen.sim_dataset import IMAGES_DIR, DatasetConfig, generate_dataset
from simgrasp.errors import UserError

build_parser()  # torch before any EGL context (see test_sim_dataset)

pytestmark = pytest.mark.sim

STORED, DENSE, SEED, IMAGES = 4, 10, 3, 3
KINDS = ("cpos", "cneg")
TINY = dataclasses.replace(
    DatasetConfig(), n_objects=2, verification=VerificationConfig(max_candidates=STORED)
)


def _quiet(line: str) -> None:
    del line


@pytest.fixture(scope="module")
def relabelled(tmp_path_factory) -> tuple[Path, Path, dict]:
    source = tmp_path_factory.mktemp("source")
    generate_dataset(source, IMAGES, SEED, 1, TINY, log=_quiet)
    out = tmp_path_factory.mktemp("dense") / "out"
    record = relabel_dataset(source, [2, 0], DENSE, out, log=_quiet)
    return source, out, record


def test_the_stored_labels_come_first_and_more_are_verified(relabelled):
    source, out, record = relabelled
    assert record["images"] == [0, 2]
    for image_id in (0, 2):
        stem = sample_stem(image_id)
        info = json.loads((out / IMAGES_DIR / f"{stem}info.json").read_text())
        stored_pos = read_rectangles(source / IMAGES_DIR / f"{stem}cpos.txt")
        stored_neg = read_rectangles(source / IMAGES_DIR / f"{stem}cneg.txt")
        dense_pos = read_rectangles(out / IMAGES_DIR / f"{stem}cpos.txt")
        dense_neg = read_rectangles(out / IMAGES_DIR / f"{stem}cneg.txt")
        np.testing.assert_allclose(dense_pos[: len(stored_pos)], stored_pos, atol=1e-4)
        np.testing.assert_allclose(dense_neg[: len(stored_neg)], stored_neg, atol=1e-4)
        assert info["n_tried_stored"] == len(stored_pos) + len(stored_neg)
        assert len(dense_pos) + len(dense_neg) == info["n_tried"]
        assert info["n_tried"] == min(DENSE, info["n_candidates"]) > info["n_tried_stored"]
        assert info["outcome_changes"] == 0  # MuJoCo is deterministic
        for suffix in ("r.png", "d.tiff"):
            assert (out / IMAGES_DIR / f"{stem}{suffix}").read_bytes() == (
                source / IMAGES_DIR / f"{stem}{suffix}"
            ).read_bytes()
    assert not (out / IMAGES_DIR / f"{sample_stem(1)}r.png").exists()
    assert record["totals"]["outcome_changes"] == 0
    assert record["totals"]["mean_tried_per_image"] > STORED


def test_the_relabelled_images_read_back_with_their_object_ids(relabelled):
    source, out, _ = relabelled
    dense, original = CornellDataset(out / IMAGES_DIR), CornellDataset(source / IMAGES_DIR)
    assert dense.image_ids == (0, 2)
    assert dense.object_ids == (original.object_ids[0], original.object_ids[2])
    listed = json.loads((out / RELABEL_FILE).read_text())["images"]
    assert listed == [0, 2]
    lines = (out / "images.jsonl").read_text().splitlines()
    assert [json.loads(line)["image_id"] for line in lines] == [0, 2]


def test_a_rerun_skips_finished_images_and_other_settings_are_refused(relabelled):
    source, out, _ = relabelled
    lines: list[str] = []
    relabel_dataset(source, [0, 2], DENSE, out, log=lines.append)
    assert "relabel: 2 images already done, 0 to go" in lines
    with pytest.raises(UserError, match="other images or settings"):
        relabel_dataset(source, [0, 2], DENSE + 1, out, log=_quiet)
    with pytest.raises(UserError, match="below the dataset's own"):
        relabel_dataset(source, [0], STORED - 1, out.parent / "fewer", log=_quiet)


def test_a_stored_label_that_is_not_redrawn_is_an_error(relabelled, tmp_path):
    source, _, _ = relabelled
    images = source / IMAGES_DIR
    path = images / f"{sample_stem(1)}cpos.txt"
    original = path.read_bytes()
    shifted = read_rectangles(path)
    if len(shifted) == 0:
        path = images / f"{sample_stem(1)}cneg.txt"
        original, shifted = path.read_bytes(), read_rectangles(path)
    shifted[0, 0] += 3.0
    write_rectangles(path, shifted)
    try:
        with pytest.raises(UserError, match="not the stored ones"):
            relabel_dataset(source, [1], DENSE, tmp_path / "out", log=_quiet)
    finally:
        path.write_bytes(original)


def _key(rect: np.ndarray) -> tuple[float, ...]:
    return tuple(np.round(rect, 3))


def test_lifted_labels_are_what_a_lifted_rectangle_does(relabelled, tmp_path):
    source, dense, _ = relabelled
    out = tmp_path / "lifted"
    record = relabel_dataset(source, [0, 2], DENSE, out, log=_quiet, execution="lifted")
    assert record["execution"] == "lifted"
    changes = 0
    for image_id in (0, 2):
        stem = sample_stem(image_id)
        top_down = [read_rectangles(dense / IMAGES_DIR / f"{stem}{k}.txt") for k in KINDS]
        lifted = [read_rectangles(out / IMAGES_DIR / f"{stem}{k}.txt") for k in KINDS]
        # the same rectangles were tried, only their outcomes may differ
        assert sorted(map(_key, np.concatenate(lifted))) == sorted(
            map(_key, np.concatenate(top_down))
        )
        for held, rects in zip((True, False), lifted, strict=True):
            for rect in rects:  # each label is what `eval --simulate` finds for it as a top-1
                trial = simulate_rectangles(source, {image_id: tuple(rect)}, log=_quiet)[0]
                assert trial["holds"] is held
        lifted_positives = set(map(_key, lifted[0]))
        for held, kind in zip((True, False), KINDS, strict=True):
            stored = read_rectangles(source / IMAGES_DIR / f"{stem}{kind}.txt")
            changes += sum((_key(r) in lifted_positives) != held for r in stored)
    assert record["totals"]["outcome_changes"] == changes
    with pytest.raises(UserError, match="other images or settings"):
        relabel_dataset(source, [0, 2], DENSE, out, log=_quiet)  # top-down into a lifted one
    with pytest.raises(UserError, match="not one of"):
        relabel_dataset(source, [0], DENSE, tmp_path / "x", log=_quiet, execution="sideways")
    assert RELABEL_EXECUTIONS == EXECUTIONS


def test_a_dataset_of_other_settings_is_refused_naming_its_revision(relabelled, tmp_path):
    source, _, _ = relabelled
    path = source / "generation.json"
    original = path.read_text()
    generation = json.loads(original)
    generation["settings"]["config"]["verification"]["grasp"]["squeeze_s"] = 0.2
    generation["software"]["git"] = "abc1234"
    path.write_text(json.dumps(generation))
    try:
        with pytest.raises(UserError, match="other than this revision's.*names abc1234"):
            relabel_dataset(source, [0], DENSE, tmp_path / "out", log=_quiet)
    finally:
        path.write_text(original)


def test_drawing_more_candidates_leaves_out_the_drawn_ones():
    rng = np.random.default_rng(0)
    first = draw_candidates(30, 8, rng)
    more = draw_candidates(30, 50, rng, exclude=first)
    assert len(first) == 8 and len(more) == 22
    assert sorted(np.concatenate([first, more]).tolist()) == list(range(30))
    # the first draw is the one verify_grasps makes: rng.choice over the indices
    again = np.sort(np.random.default_rng(0).choice(30, size=8, replace=False))
    np.testing.assert_array_equal(first, again)


def test_stored_outcomes_interleave_the_tried_rectangles():
    tried = np.array([[10.0, 20.0, 30.0, 10.0, 89.9999], [5.0, 5.0, 5.0, 5.0, 0.0], [7.0] * 5])
    positives, negatives = tried[[0, 2]], tried[[1]]
    negatives[0, 4] = 180.0  # the same rectangle, its angle modulo 180
    np.testing.assert_array_equal(stored_outcomes(tried, positives, negatives), [1, 0, 1])
    assert stored_outcomes(tried, positives[:1], negatives) is None  # one missing
    assert stored_outcomes(tried, positives[::-1], negatives) is None  # out of order
    assert stored_outcomes(tried + [0.01, 0, 0, 0, 0], positives, negatives) is None


def test_near_identical_twins_are_split_as_the_rechecked_outcome_prefers():
    # a box's twin grasps 0.001 px apart: one held, one did not; either split fits
    twin = np.array([164.171, 91.926, 35.258, 16.104, 47.605])
    tried = np.stack([twin, twin + 0.0005, [5.0, 5.0, 5.0, 5.0, 0.0]])
    positives, negatives = tried[[0]], tried[[1, 2]]
    for prefer in ([1, 0, 0], [0, 1, 0]):
        held = stored_outcomes(tried, positives, negatives, prefer=np.array(prefer, bool))
        np.testing.assert_array_equal(held, prefer)


def test_cli_relabel_rejects_bad_input(relabelled, tmp_path, capsys):
    source, _, _ = relabelled
    with pytest.raises(SystemExit) as exit_info:
        main(["relabel", "--data", str(source), "--images", "x", "--out", str(tmp_path)])
    assert exit_info.value.code == 2  # no --candidates
    listing = tmp_path / "ids.json"
    listing.write_text(json.dumps({"some": [0, 99]}))
    args = ["relabel", "--data", str(source), "--candidates", "8", "--out", str(tmp_path / "o")]
    assert main([*args, "--images", f"{listing}:some"]) == 2
    assert "not in the dataset" in capsys.readouterr().err
    assert main([*args, "--images", f"{listing}:other"]) == 2
    assert "has no key" in capsys.readouterr().err
    assert main([*args[:2], str(tmp_path), *args[3:], "--images", f"{listing}:some"]) == 2
    assert "generation.json" in capsys.readouterr().err
