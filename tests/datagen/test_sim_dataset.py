"""The simulated dataset: training objects kept apart from the benchmark, free-gripper labels
that really simulate, Cornell layout, determinism, resumability, splits, CLI."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from simgrasp.cli.main import build_parser, main
from simgrasp.control import build_arm_world
from simgrasp.control.free_gripper import FreeGripperWorld
from simgrasp.data.cornell import CornellDataset, read_rectangles, sample_stem
from simgrasp.datagen.label_verification import VerificationConfig
from simgrasp.datagen.sim_dataset import (
    IMAGE_FILES,
    IMAGES_DIR,
    OBJECTS_DIR,
    DatasetConfig,
    SplitConfig,
    generate_dataset,
    held_out_splits,
    image_rngs,
)
from simgrasp.datagen.training_library import (
    TRAINING_MANIFEST,
    TrainingLibrary,
    benchmark_sha256s,
    build_training_library,
    check_isolation,
    plan_library,
)
from simgrasp.errors import UserError
from simgrasp.grasp.outcome import Failure
from simgrasp.grasp.pose import GraspPose
from simgrasp.objects.generators import BENCHMARK_SEED, GENERATORS
from simgrasp.objects.generators.training_families import GENERIC_FAMILIES, TRAINING_FAMILIES
from simgrasp.objects.manifest import read_manifest
from tests.helpers import box_asset

# Import every command module (torch among them) now, before a test opens a renderer:
# importing torch after an EGL context exists crashes this machine's Mesa.
build_parser()

#: A tiny dataset: few objects, few candidates per image.
TINY = dataclasses.replace(
    DatasetConfig(), n_objects=2, verification=VerificationConfig(max_candidates=6)
)

pytestmark = pytest.mark.sim  # every test here drives MuJoCo
TINY_IMAGES, TINY_SEED = 3, 7


# --- training objects ---------------------------------------------------------------------------


def test_training_families_are_the_familiar_generators_and_generic_shapes():
    familiar = {name for name, g in GENERATORS.items() if g.split == "familiar"}
    assert len(familiar) == 12
    assert set(TRAINING_FAMILIES) == familiar | set(GENERIC_FAMILIES)


@pytest.fixture(scope="module")
def one_per_family(tmp_path_factory):
    """One built instance of every training family."""
    instances = plan_library(3, len(TRAINING_FAMILIES))
    return build_training_library(tmp_path_factory.mktemp("objects"), instances)


def test_training_manifest_has_no_benchmark_mesh_and_no_unseen_category(one_per_family):
    manifest = json.loads((one_per_family.directory / TRAINING_MANIFEST).read_text())
    records = manifest["objects"]
    assert {r["family"] for r in records} == set(TRAINING_FAMILIES)
    benchmark = benchmark_sha256s()
    assert len(benchmark) == len(GENERATORS)
    unseen = {name for name, g in GENERATORS.items() if g.split == "unseen"}
    for record in records:
        assert record["visual_sha256"] not in benchmark
        assert record["seed"] != BENCHMARK_SEED
        assert (one_per_family.directory / record["visual_mesh"]).is_file()
        # no unseen object's generator, as the family or as the instance's name
        assert record["family"] not in unseen
        assert record["name"].rsplit("_", 1)[0] == record["family"]


def test_isolation_check_rejects_a_benchmark_mesh():
    benchmark_record = dict(read_manifest()[0], family=read_manifest()[0]["name"])
    with pytest.raises(RuntimeError, match="benchmark mesh"):
        check_isolation([benchmark_record])


def test_familiar_instances_differ_from_the_benchmark_params(one_per_family):
    for record in one_per_family.records:
        if record["family"] in GENERATORS:
            default = dataclasses.asdict(GENERATORS[record["family"]].default_params)
            assert json.loads(json.dumps(default)) != record["params"], record["name"]


# --- physics verification -------------------------------------------------------------------------


@pytest.fixture(scope="module")
def long_box(tmp_path_factory):
    """A 16 x 4 x 4 cm, 150 g box at rest, and a free gripper world for it."""
    asset = box_asset(tmp_path_factory.mktemp("box"), size_m=(0.16, 0.04, 0.04), mass_kg=0.15)
    world = build_arm_world(asset)
    position, quat = world.spawn_object(np.random.default_rng(0))
    return asset, position, quat, FreeGripperWorld(asset)


def _box_axes(quat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    yaw = 2.0 * np.arctan2(quat[3], quat[0])
    return np.array([np.cos(yaw), np.sin(yaw), 0.0]), np.array([-np.sin(yaw), np.cos(yaw), 0.0])


def test_a_grasp_across_the_box_holds_it(long_box):
    asset, position, quat, gripper = long_box
    long_axis, short_axis = _box_axes(quat)
    top = position + [0.0, 0.0, asset.size_m[2]]
    result = gripper.try_grasp(position, quat, GraspPose(top, [0, 0, -1], short_axis, 0.06))
    assert result.success, result
    assert result.lift_m == pytest.approx(gripper.grasp_config.execution.lift_m, abs=0.01)


def test_a_grasp_along_the_box_wider_than_the_gripper_fails(long_box):
    asset, position, quat, gripper = long_box
    long_axis, _ = _box_axes(quat)
    top = position + [0.0, 0.0, asset.size_m[2]]
    result = gripper.try_grasp(position, quat, GraspPose(top, [0, 0, -1], long_axis, 0.11))
    assert not result.success
    assert result.lift_m < 0.01


def test_a_grasp_beside_the_box_closes_on_nothing(long_box):
    asset, position, quat, gripper = long_box
    _, short_axis = _box_axes(quat)
    top = position + [0.0, 0.0, asset.size_m[2]] + 0.08 * short_axis
    result = gripper.try_grasp(position, quat, GraspPose(top, [0, 0, -1], short_axis, 0.06))
    assert result.failure is Failure.EMPTY_GRASP


def test_a_free_grasp_trial_is_repeatable(long_box):
    asset, position, quat, gripper = long_box
    _, short_axis = _box_axes(quat)
    grasp = GraspPose(position + [0.0, 0.0, 0.04], [0, 0, -1], short_axis, 0.06)
    first = gripper.try_grasp(position, quat, grasp)
    qpos = gripper.data.qpos.copy()
    second = gripper.try_grasp(position, quat, grasp)
    assert first == second
    np.testing.assert_array_equal(qpos, gripper.data.qpos)


# --- the dataset -------------------------------------------------------------------------------


def _generate(out: Path, lines: list[str] | None = None) -> dict:
    log = (lambda line: lines.append(line)) if lines is not None else (lambda line: None)
    return generate_dataset(out, TINY_IMAGES, TINY_SEED, 1, TINY, SplitConfig(), log=log)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory) -> tuple[Path, dict]:
    out = tmp_path_factory.mktemp("tiny")
    return out, _generate(out)


def test_tiny_dataset_reads_back_in_the_cornell_layout(tiny):
    out, record = tiny
    images = out / IMAGES_DIR
    dataset = CornellDataset(out)
    assert dataset.image_ids == tuple(range(TINY_IMAGES))
    infos = [json.loads(line) for line in (out / "images.jsonl").read_text().splitlines()]
    for k, info in enumerate(infos):
        sample = dataset[k]
        stem = images / sample_stem(info["image_id"])
        assert sample.rgb.shape == (320, 320, 3) and sample.depth_m.shape == (320, 320)
        assert sample.object_id == info["object"] == record["image_objects"][str(k)]
        np.testing.assert_allclose(sample.grasps, read_rectangles(Path(f"{stem}cpos.txt")))
        assert len(sample.grasps) == info["n_positive"]
        assert len(sample.negative_grasps) == info["n_negative"]
        assert info["n_tried"] == min(6, info["n_candidates"])
        inside = (sample.grasps[:, :2] >= 0) & (sample.grasps[:, :2] < 320)
        assert inside.all()
    assert record["totals"]["images"] == TINY_IMAGES
    assert record["totals"]["positives"] > 0
    assert record["settings"]["seed"] == TINY_SEED
    assert set(record["software"]) >= {"mujoco", "numpy", "simgrasp"}
    assert (out / OBJECTS_DIR / TRAINING_MANIFEST).is_file()


def _image_bytes(out: Path, image_id: int) -> dict[str, bytes]:
    stem = out / IMAGES_DIR / sample_stem(image_id)
    files = {s: Path(f"{stem}{s}").read_bytes() for s in IMAGE_FILES if s != "info.json"}
    files["rgb"] = cv2.imread(f"{stem}r.png").tobytes()  # pixels, not the png encoding
    files["depth"] = cv2.imread(f"{stem}d.tiff", cv2.IMREAD_UNCHANGED).tobytes()
    del files["r.png"], files["d.tiff"]
    return files


def test_same_seed_gives_identical_images_and_labels(tiny, tmp_path):
    out, _ = tiny
    _generate(tmp_path)
    for i in range(TINY_IMAGES):
        assert _image_bytes(out, i) == _image_bytes(tmp_path, i)


def test_a_second_run_skips_finished_images_and_redoes_a_missing_one(tiny):
    out, _ = tiny
    before = {i: _image_bytes(out, i) for i in range(TINY_IMAGES)}
    lines: list[str] = []
    _generate(out, lines)
    assert any(f"{TINY_IMAGES} of {TINY_IMAGES} images already done" in line for line in lines)
    (out / IMAGES_DIR / f"{sample_stem(1)}info.json").unlink()
    lines.clear()
    _generate(out, lines)
    assert any(f"{TINY_IMAGES - 1} of {TINY_IMAGES} images already done" in line for line in lines)
    assert {i: _image_bytes(out, i) for i in range(TINY_IMAGES)} == before


def test_resuming_with_other_settings_is_refused(tiny):
    out, _ = tiny
    other = dataclasses.replace(TINY, verification=VerificationConfig(max_candidates=5))
    with pytest.raises(UserError, match="other settings"):
        generate_dataset(out, TINY_IMAGES, TINY_SEED, 1, other, log=lambda line: None)


def test_image_streams_depend_only_on_seed_and_image():
    a, b = image_rngs(1, 5), image_rngs(1, 5)
    assert a.pose.random() == b.pose.random()
    assert image_rngs(1, 5).pose.random() != image_rngs(1, 6).pose.random()
    assert image_rngs(1, 5).pose.random() != image_rngs(2, 5).pose.random()


def test_held_out_splits_partition_the_images_and_keep_test_objects_out():
    records = tuple(
        {"name": f"{family}_{k:03d}", "family": family}
        for family in ("banana", "cup", "generic_box")
        for k in range(5)
    )
    library = TrainingLibrary(Path("objects"), records)
    image_objects = {i: records[i % len(records)]["name"] for i in range(200)}
    splits = held_out_splits(library, image_objects, SplitConfig(0, 0.2, 0.1))
    parts = [splits[k] for k in ("train_images", "image_test_images", "object_test_images")]
    assert sorted(sum(parts, [])) == list(range(200))
    held = set(splits["object_test_objects"])
    assert {name.rsplit("_", 1)[0] for name in held} == {"banana", "cup", "generic_box"}
    assert len(held) == 3  # one of each family's five
    assert all(image_objects[i] in held for i in splits["object_test_images"])
    assert not any(image_objects[i] in held for i in splits["train_images"])
    assert len(splits["image_test_images"]) == round(
        0.1 * (200 - len(splits["object_test_images"]))
    )


def test_cli_dataset_rejects_bad_input(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["dataset", "--out", str(tmp_path), "--images", "0"])
    assert exit_info.value.code == 2
    file = tmp_path / "file"
    file.write_text("")
    assert main(["dataset", "--out", str(file), "--images", "1"]) == 2
    assert "is a file" in capsys.readouterr().err


def test_a_relative_out_folder_works(tmp_path, monkeypatch):
    # MuJoCo resolves a relative mesh path against the scene's folder, not the working one
    monkeypatch.chdir(tmp_path)
    record = generate_dataset(Path("relative"), 1, TINY_SEED, 1, TINY, log=lambda line: None)
    assert record["totals"]["images"] == 1
    assert (tmp_path / "relative" / IMAGES_DIR / f"{sample_stem(0)}info.json").is_file()
