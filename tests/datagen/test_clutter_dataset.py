"""Clutter images in the simulated dataset (issue 31): several training objects in a pile or
packed, every candidate verified on its object with the neighbours in place, so that a label
across two touching objects, or one whose lift takes a neighbour along, is a negative."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from simgrasp.cli.main import build_parser
from simgrasp.control.free_gripper import FreeGripperWorld
from simgrasp.data.cornell import CornellDataset, read_rectangles, sample_stem
from simgrasp.data.splits import OBJECT_SEPARATOR
from simgrasp.datagen.label_verification import (
    VerificationConfig,
    candidate_grasp,
    verify_candidates,
)
from simgrasp.datagen.rectangle_trials import simulate_rectangles
from simgrasp.datagen.sim_dataset import (
    IMAGES_DIR,
    ClutterImages,
    DatasetConfig,
    SplitConfig,
    dataset_config,
    generate_dataset,
    held_out_splits,
    image_object,
    settings_record,
)
from simgrasp.datagen.training_library import TrainingLibrary
from simgrasp.grasp.outcome import Failure
from simgrasp.grasp.pose import GraspPose
from simgrasp.groundtruth.grasp_labels import ViewGrasps
from tests.helpers import box_asset

build_parser()  # torch before any EGL context (see test_sim_dataset.py)

UPRIGHT = np.array([1.0, 0.0, 0.0, 0.0])
#: Across the tall box's y faces, from straight above (the jaw along world y).
JAW_Y = np.array([0.0, 1.0, 0.0])


@pytest.fixture(scope="module")
def two_boxes(tmp_path_factory):
    """A tall 4 x 4 x 6 cm box and a 3 cm cube in one free-gripper world; the tall box's
    rest position on the table."""
    folder = tmp_path_factory.mktemp("boxes")
    (folder / "tall").mkdir()
    (folder / "cube").mkdir()
    tall = box_asset(folder / "tall", (0.04, 0.04, 0.06), 0.12)
    cube = dataclasses.replace(box_asset(folder / "cube", (0.03, 0.03, 0.03), 0.03), name="cube")
    world = FreeGripperWorld([tall, cube])
    return world, np.array([0.6, 0.25, world.table_height_m])


def _tall_box_grasps(at_m: np.ndarray) -> ViewGrasps:
    """One candidate: the tall box gripped across its y faces from its top (4 cm apart)."""
    return ViewGrasps(
        rects=np.array([[160.0, 160.0, 40.0, 20.0, 0.0]]),
        scores=np.array([0.9]),
        top_m=(at_m + [0.0, 0.0, 0.06])[None],
        jaw_axis=JAW_Y[None],
        width_m=np.array([0.04]),
    )


def _grasp_pose(tall_m: np.ndarray) -> GraspPose:
    return candidate_grasp(_tall_box_grasps(tall_m), 0, VerificationConfig().opening_margin_m)


def _label(world, tall_m, cube_pose) -> tuple[bool, dict]:
    labels = verify_candidates(
        world,
        [(tall_m, UPRIGHT), cube_pose],
        _tall_box_grasps(tall_m),
        np.array([0]),
        VerificationConfig().opening_margin_m,
        owners=np.array([0]),
        neighbour_lift_m=ClutterImages().neighbour_lift_m,
    )
    return bool(labels.held[0]), labels.failures


def test_a_grasp_that_holds_the_box_alone_is_a_positive(two_boxes):
    world, tall_m = two_boxes
    away = (np.array([0.6, 0.0, world.table_height_m]), UPRIGHT)  # 25 cm off, untouched
    assert _label(world, tall_m, away) == (True, {})


def test_the_same_grasp_with_a_cube_touching_along_the_jaw_is_a_negative(two_boxes):
    # the cube stands against the box's +y face (2 + 1.5 cm from its centre): the finger
    # that would pass there lands on it, so the rectangle spans two touching objects
    world, tall_m = two_boxes
    touching = (tall_m + [0.0, 0.035, 0.0], UPRIGHT)
    held, failures = _label(world, tall_m, touching)
    assert not held and sum(failures.values()) == 1


def test_the_same_grasp_lifting_a_cube_resting_on_the_box_is_a_negative(two_boxes):
    world, tall_m = two_boxes
    on_top = (tall_m + [0.0, 0.0, 0.06], UPRIGHT)
    assert _label(world, tall_m, on_top) == (False, {"lifted_neighbour": 1})
    # the target itself was held: the free gripper says so, and why it is still a negative
    lift_m = ClutterImages().neighbour_lift_m
    result = world.try_grasp_in_scene([(tall_m, UPRIGHT), on_top], 0, _grasp_pose(tall_m), lift_m)
    assert result.failure is Failure.LIFTED_NEIGHBOUR
    assert result.lift_m == pytest.approx(world.grasp_config.execution.lift_m, abs=0.01)


def test_a_scene_grasp_needs_a_pose_per_object_and_a_target_among_them(two_boxes):
    world, tall_m = two_boxes
    with pytest.raises(ValueError, match="a pose for each of 2 objects"):
        world.try_grasp_in_scene([(tall_m, UPRIGHT)], 0, _grasp_pose(tall_m), 0.03)
    with pytest.raises(ValueError, match="target 2"):
        world.try_grasp_in_scene([(tall_m, UPRIGHT)] * 2, 2, _grasp_pose(tall_m), 0.03)


# --- which images are clutter, and their splits -------------------------------------------------

NAMES = [f"{family}_{k:03d}" for family in ("banana", "cup", "generic_box") for k in range(4)]


def test_without_clutter_every_image_shows_the_object_it_always_did():
    # a dataset made before clutter images existed draws the same objects and settings
    for i in range(200):
        assert image_object(3, i, NAMES, DatasetConfig()) == image_object(3, i, NAMES)
    assert "clutter" not in settings_record(3, DatasetConfig())["config"]
    with_clutter = DatasetConfig(clutter=ClutterImages(0.5))
    assert settings_record(3, with_clutter)["config"]["clutter"]["fraction"] == 0.5
    # and its generation.json still names this revision's settings
    old = {"settings": settings_record(3, DatasetConfig())}
    assert dataset_config(old) == DatasetConfig()
    assert dataset_config({"settings": settings_record(3, with_clutter)}) == with_clutter


def test_a_share_of_the_images_are_scenes_of_two_to_six_distinct_objects():
    config = DatasetConfig(clutter=ClutterImages(0.3))
    names = [image_object(3, i, NAMES, config) for i in range(2000)]
    scenes = [n.split(OBJECT_SEPARATOR) for n in names if OBJECT_SEPARATOR in n]
    assert abs(len(scenes) / 2000 - 0.3) < 3 * np.sqrt(0.3 * 0.7 / 2000)
    assert {len(s) for s in scenes} == {2, 3, 4, 5, 6}
    assert all(len(set(s)) == len(s) and set(s) <= set(NAMES) for s in scenes)
    # the first object is the single-object image's own: the other images do not change
    assert all(
        n.split(OBJECT_SEPARATOR)[0] == image_object(3, i, NAMES) for i, n in enumerate(names)
    )


def test_a_clutter_image_with_a_held_out_object_is_in_the_object_wise_test_set():
    records = tuple({"name": n, "family": n.rsplit("_", 1)[0]} for n in NAMES)
    library = TrainingLibrary(Path("objects"), records)
    config = DatasetConfig(clutter=ClutterImages(0.5))
    image_objects = {i: image_object(5, i, NAMES, config) for i in range(300)}
    splits = held_out_splits(library, image_objects, SplitConfig(0, 0.25, 0.1))
    held = set(splits["object_test_objects"])

    def holds_a_test_object(i: int) -> bool:
        return bool(held & set(image_objects[i].split(OBJECT_SEPARATOR)))

    assert not any(map(holds_a_test_object, splits["train_images"] + splits["image_test_images"]))
    assert all(map(holds_a_test_object, splits["object_test_images"]))
    assert any(OBJECT_SEPARATOR in image_objects[i] for i in splits["object_test_images"])
    assert any(OBJECT_SEPARATOR in image_objects[i] for i in splits["train_images"])


# --- a tiny clutter dataset, simulated ----------------------------------------------------------

CLUTTER = dataclasses.replace(
    DatasetConfig(),
    n_objects=3,
    verification=VerificationConfig(max_candidates=6),
    clutter=ClutterImages(1.0),
)


@pytest.fixture(scope="module")
def tiny_clutter(tmp_path_factory) -> tuple[Path, dict]:
    """A dataset of 2 clutter images of 2-3 objects (seed 11) and its generation record."""
    out = tmp_path_factory.mktemp("tiny_clutter")
    return out, generate_dataset(out, 2, 11, 1, CLUTTER, log=lambda line: None)


@pytest.mark.sim
def test_a_tiny_clutter_dataset_labels_every_object_of_each_scene_in_place(tiny_clutter, tmp_path):
    folder, record = tiny_clutter
    infos = [json.loads(line) for line in (folder / "images.jsonl").read_text().splitlines()]
    dataset = CornellDataset(folder)
    assert sum(record["totals"]["clutter_images"].values()) == 2
    for k, info in enumerate(infos):
        objects = info["object"].split(OBJECT_SEPARATOR)
        assert 2 <= len(objects) <= 3 and info["arrangement"] in ("pile", "packed")
        assert dataset[k].object_id == info["object"] == record["image_objects"][str(k)]
        in_scene = info["in_scene"]
        assert {o["object"] for o in in_scene} <= set(objects)
        # the view's candidates are those of the objects left in the workspace, all of them
        assert sum(o["candidates"] for o in in_scene) == info["n_candidates"]
        assert info["n_tried"] == min(6, info["n_candidates"])
        assert info["n_positive"] + info["n_negative"] == info["n_tried"]
        for o in in_scene:  # each rests on the table inside the workspace (+3 cm)
            x, y, z = o["position_m"]
            assert abs(x - 0.6) <= 0.18 and abs(y - 0.25) <= 0.18 and z > -0.02
    # the same seed gives the same images: rerun into a second folder
    again = generate_dataset(tmp_path / "again", 2, 11, 1, CLUTTER, log=lambda line: None)
    assert again["image_objects"] == record["image_objects"]
    for k in range(2):
        for suffix in ("cpos.txt", "cneg.txt"):
            stem = f"pcd{k:04d}{suffix}"
            assert (folder / IMAGES_DIR / stem).read_text() == (
                tmp_path / "again" / IMAGES_DIR / stem
            ).read_text()


@pytest.mark.sim
def test_a_clutter_image_s_rectangles_are_simulated_on_their_target_in_the_scene(tiny_clutter):
    """`eval --simulate` in a clutter image: each rectangle is executed on the object it aims
    at, the neighbours in place. (Executed on the image's first object alone, as before, a
    rectangle on another object could not hold.)"""
    folder, _ = tiny_clutter
    infos = [json.loads(line) for line in (folder / "images.jsonl").read_text().splitlines()]

    def outcomes(kind: str) -> list[tuple[dict, list[str]]]:
        return [
            (
                simulate_rectangles(folder, {k: tuple(rect)}, log=lambda line: None)[0],
                info["object"].split(OBJECT_SEPARATOR),
            )
            for k, info in enumerate(infos)
            for rect in read_rectangles(folder / IMAGES_DIR / f"{sample_stem(k)}{kind}.txt")
        ]

    positives, negatives = outcomes("cpos"), outcomes("cneg")
    assert len(positives) >= 5 and len(negatives) >= 5
    assert all(o["target"] in objects for o, objects in positives + negatives)
    assert any(o["holds"] and o["target"] != objects[0] for o, objects in positives)
    assert np.mean([o["holds"] for o, _ in negatives]) <= 0.5
