"""The simulated grasp dataset: the simulation's answer to Cornell (``simgrasp dataset``).

Image ``i`` of a dataset seeded ``S`` depends only on ``(S, i)`` (:func:`image_rngs`): its
training object (drawn from the library of :mod:`simgrasp.datagen.training_objects`), or,
in a share ``clutter.fraction`` of the images, a clutter scene of 2 to 6 of them in a pile or
packed (:mod:`simgrasp.sim.clutter`, as the benchmark's clutter protocol makes its scenes),
the object's pose (a seeded spawn that settles), its appearance (:mod:`simgrasp.data.
scene_variation`: object and table colours and textures, lights, a small head-camera jitter,
the depth sensor ``kinect`` or ``ideal``), and which candidates are tried. The head camera
renders RGB and depth (320 x 320, as in a benchmark trial, the arm out of view); the view's
geometric grasp rectangles are verified by the free gripper
(:mod:`simgrasp.datagen.label_verification`); held grasps are written as ``cpos``, failed
ones as ``cneg``. A clutter image's candidates are those of all its objects, each verified
on its object with the neighbours in place (a grasp that collides with or lifts a neighbour
is a negative).

Layout of ``DIR``:

- ``images/``: the Cornell layout of :mod:`simgrasp.data.cornell` (``pcdXXXXr.png``,
  ``pcdXXXXd.tiff``, ``pcdXXXXcpos.txt``, ``pcdXXXXcneg.txt``, ``z.txt`` with the object
  instance and its family; a clutter image's objects joined by ``+``), plus
  ``pcdXXXXinfo.json`` per image (object, pose, appearance, candidates tried and kept,
  failure reasons, seconds), written last: an image whose five
  files exist is finished, and a re-run skips it.
- ``objects/``: the training library (meshes, convex parts, grasp candidates,
  ``training_manifest.json``).
- ``images.jsonl``: every image's info, one line each, by image number.
- ``generation.json``: settings, software versions, totals, throughput, the image -> object
  mapping and the held-out splits (:func:`held_out_splits`).
"""

from __future__ import annotations

import dataclasses
import functools
import json
import multiprocessing
import platform
import time
from collections import Counter, defaultdict
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import cv2
import mujoco
import numpy as np
import trimesh

from simgrasp import __version__
from simgrasp.camera_model import CameraFrame
from simgrasp.control.arm_scene import ArmScene
from simgrasp.control.free_gripper import FreeGripperWorld, ObjectPose
from simgrasp.data.cornell import sample_stem, write_sample
from simgrasp.data.splits import OBJECT_SEPARATOR
from simgrasp.datagen.label_verification import (
    VerificationConfig,
    VerifiedLabels,
    verify_grasps,
)
from simgrasp.datagen.scene_variation import (
    ModelAppearance,
    SceneVariation,
    VariationRanges,
    add_texture_bank,
    draw_variation,
)
from simgrasp.datagen.training_library import TrainingLibrary, build_training_library, plan_library
from simgrasp.errors import UserError
from simgrasp.groundtruth.grasp_labels import LabelConfig, ViewGrasps, ground_truth_grasps
from simgrasp.output_paths import write_text_atomically
from simgrasp.provenance import git_revision
from simgrasp.sim.clutter import ARRANGEMENTS, ClutterConfig, place_objects
from simgrasp.sim.depth_sensor import sense
from simgrasp.sim.robot import HEAD_CAMERA
from simgrasp.sim.world import WorldConfig

IMAGES_DIR = "images"
OBJECTS_DIR = "objects"
GENERATION_FILE = "generation.json"
IMAGE_LOG = "images.jsonl"
#: The files of one finished image, after its ``pcdXXXX`` stem; ``info.json`` comes last.
IMAGE_FILES = ("r.png", "d.tiff", "cpos.txt", "cneg.txt", "info.json")
#: Most images of one object a worker renders in one go (progress granularity).
IMAGES_PER_TASK = 8


@dataclass(frozen=True)
class ClutterImages:
    """The clutter images of a dataset.

    Attributes:
        fraction: share of the images that are clutter scenes (0: none).
        scene: how a scene is made (its ``arrangement`` is drawn per image, pile or packed,
            half each).
        neighbour_lift_m: a grasp that lifts another object of the scene this far above its
            rest height is a negative [m].
    """

    fraction: float = 0.0
    scene: ClutterConfig = field(
        default_factory=lambda: ClutterConfig(min_objects=2, max_objects=6)
    )
    neighbour_lift_m: float = 0.03


@dataclass(frozen=True)
class DatasetConfig:
    """Everything that defines a dataset's images besides its seed and size.

    Attributes:
        n_objects: training instances in the library (dealt over the families).
        world: the simulated world (camera, image size, timestep, spawn).
        labels: the geometric candidates' acceptance rules.
        variation: the appearance ranges.
        verification: how many candidates are tried, and how.
        clutter: the clutter images (none by default).
    """

    n_objects: int = 300
    world: WorldConfig = field(default_factory=WorldConfig)
    labels: LabelConfig = field(default_factory=LabelConfig)
    variation: VariationRanges = field(default_factory=VariationRanges)
    verification: VerificationConfig = field(default_factory=VerificationConfig)
    clutter: ClutterImages = field(default_factory=ClutterImages)


@dataclass(frozen=True)
class SplitConfig:
    """Held-out test splits (they do not change any image; recomputed on every run).

    Attributes:
        seed: seed of the split draws.
        object_test_fraction: share of each family's instances held out: all their images
            form the object-wise test set.
        image_test_fraction: share of the other images held out as the image-wise test set.
    """

    seed: int = 0
    object_test_fraction: float = 0.1
    image_test_fraction: float = 0.1


@dataclass(frozen=True)
class ImageRngs:
    """The independent random streams of one image."""

    object: np.random.Generator
    pose: np.random.Generator
    appearance: np.random.Generator
    sensor: np.random.Generator
    candidates: np.random.Generator
    scene: np.random.Generator


def image_rngs(seed: int, image_id: int) -> ImageRngs:
    """The streams of image ``image_id`` of a dataset seeded ``seed``: they depend on
    ``(seed, image_id)`` only (``scene``, the sixth, came with clutter images: the other
    five are those of a dataset made before)."""
    children = np.random.SeedSequence([int(seed), int(image_id)]).spawn(6)
    return ImageRngs(*(np.random.default_rng(c) for c in children))


def image_object(
    seed: int, image_id: int, object_names: list[str], config: DatasetConfig | None = None
) -> str:
    """The training object image ``image_id`` shows; for a clutter image (a share
    ``config.clutter.fraction`` of them), its 2 to 6 distinct objects joined by
    :data:`OBJECT_SEPARATOR`, the first drawn as a single-object image draws its object."""
    rngs = image_rngs(seed, image_id)
    first = object_names[int(rngs.object.integers(len(object_names)))]
    if config is None or rngs.scene.uniform() >= config.clutter.fraction:
        return first
    limits = config.clutter.scene
    count = int(rngs.scene.integers(limits.min_objects, limits.max_objects + 1))
    others = [name for name in object_names if name != first]
    chosen = rngs.scene.choice(len(others), size=min(count - 1, len(others)), replace=False)
    return OBJECT_SEPARATOR.join([first, *(others[int(k)] for k in chosen)])


def scene_objects(image_object_name: str) -> list[str]:
    """The training objects of an image's object name (one, or a clutter image's several)."""
    return image_object_name.split(OBJECT_SEPARATOR)


def image_done(images_dir: Path, image_id: int) -> bool:
    """Whether every file of image ``image_id`` exists."""
    stem = sample_stem(image_id)
    return all((images_dir / f"{stem}{suffix}").is_file() for suffix in IMAGE_FILES)


class ObjectScene(ArmScene):
    """One training object's :class:`~simgrasp.control.arm_scene.ArmScene` (with the texture
    bank), its appearance controls, free gripper and grasp candidates, reused for all its
    images; or a clutter image's objects (``name`` joins them with :data:`OBJECT_SEPARATOR`).

    Attributes:
        name: the image's object name; ``names`` its objects, in the world's order.
        records, all_candidates: each object's library record and grasp candidates;
            ``record`` and ``candidates`` are the first object's.
        gripper: the free gripper world of the first object alone (built on first use: a
            clutter image needs the one of :meth:`gripper_for` instead).
    """

    def __init__(self, library: TrainingLibrary, name: str, config: DatasetConfig) -> None:
        self.names = tuple(scene_objects(name))
        super().__init__([library.asset(n) for n in self.names], config.world, add_texture_bank)
        self.name = name
        self.records = tuple(library.record(n) for n in self.names)
        self.record = self.records[0]
        self.all_candidates = tuple(library.candidates(n) for n in self.names)
        self.candidates = self.all_candidates[0]
        self.appearance = ModelAppearance(self.world.model, HEAD_CAMERA, len(self.names))
        self._config = config

    @functools.cached_property
    def gripper(self) -> FreeGripperWorld:
        return FreeGripperWorld(self.asset, self._config.world, self._config.verification.grasp)

    def gripper_for(self, objects: tuple[int, ...]) -> FreeGripperWorld:
        """The free gripper world of the objects ``objects`` (indices into ``names``, in
        that order): :attr:`gripper` for the first alone (or for none: nothing to try),
        else built for them."""
        if objects in ((), (0,)):
            return self.gripper
        assets = [self.assets[i] for i in objects]
        return FreeGripperWorld(assets, self._config.world, self._config.verification.grasp)


def _rounded(values: Iterable[float]) -> list[float]:
    return [round(float(v), 6) for v in values]


@dataclass(frozen=True)
class RenderedView:
    """One image's scene as the head camera sees it, before any candidate is tried.

    Attributes:
        rngs: the image's streams; ``candidates`` is still unused.
        variation: the appearance drawn (a clutter image's first object's look, table,
            lights and camera).
        position_m, quat_wxyz: the first object's settled pose (world frame) [m].
        frame: the camera's capture (RGB and true depth).
        depth_m: ``(H, W)`` the depth sensor's output [m], NaN for holes.
        grasps: the view's geometric candidates (of every object in the scene).
        render_s: wall time so far [s].
        objects: the scene's objects that rest in the workspace (indices into the scene's
            ``names``); a single-object image's is ``(0,)``.
        poses: each of ``objects``' settled pose (world frame).
        owners: ``(M,)`` the position in ``objects`` of each candidate's object.
        arrangement: ``pile`` or ``packed`` for a clutter image, None otherwise.
    """

    rngs: ImageRngs
    variation: SceneVariation
    position_m: np.ndarray
    quat_wxyz: np.ndarray
    frame: CameraFrame
    depth_m: np.ndarray
    grasps: ViewGrasps
    render_s: float
    objects: tuple[int, ...]
    poses: tuple[ObjectPose, ...]
    owners: np.ndarray
    arrangement: str | None


def render_view(
    scene: ObjectScene, seed: int, image_id: int, config: DatasetConfig
) -> RenderedView:
    """Pose, dress and render image ``image_id`` of a dataset seeded ``seed`` (it depends on
    ``(seed, image_id)`` only), and find its geometric grasp candidates: those of the object,
    or of every object a clutter scene keeps in the workspace."""
    clock = time.perf_counter()
    rngs = image_rngs(seed, image_id)
    world = scene.world
    variation = draw_variation(rngs.appearance, scene.asset.rgba, config.variation)
    neighbours = [
        draw_variation(rngs.appearance, a.rgba, config.variation) for a in scene.assets[1:]
    ]
    scene.appearance.apply(variation, neighbours)
    world.reset()
    arrangement = None
    if len(scene.assets) == 1:
        world.spawn_object(rngs.pose)
        objects = [0]
    else:
        arrangement = ARRANGEMENTS[int(rngs.pose.integers(len(ARRANGEMENTS)))]
        clutter = dataclasses.replace(config.clutter.scene, arrangement=arrangement)
        objects = place_objects(world, clutter, rngs.pose)
    mujoco.mj_forward(world.model, world.data)
    frame = scene.camera.capture(world.data)
    depth_m = sense(frame, world, variation.depth_sensor, rngs.sensor)
    poses, parts = [], []
    for index in objects:
        world.focus(index)
        poses.append(world.object_pose())
        parts.append(
            ground_truth_grasps(
                scene.all_candidates[index],
                world.T_world_object(),
                world.table_height_m,
                frame,
                config.labels,
            )
        )
    world.focus(0)
    position, quat = world.object_pose()
    owners = np.array([k for k, grasps in enumerate(parts) for _ in range(len(grasps))], dtype=int)
    return RenderedView(
        rngs,
        variation,
        position,
        quat,
        frame,
        depth_m,
        ViewGrasps.concatenate(parts),
        time.perf_counter() - clock,
        tuple(objects),
        tuple(poses),
        owners,
        arrangement,
    )


def verify_view(scene: ObjectScene, view: RenderedView, config: DatasetConfig) -> VerifiedLabels:
    """Verify up to ``config.verification.max_candidates`` of the view's candidates (drawn
    with its ``candidates`` stream) on the objects of the scene, each on its own object."""
    return verify_grasps(
        scene.gripper_for(view.objects),
        view.poses,
        view.grasps,
        view.rngs.candidates,
        config.verification,
        owners=view.owners,
        neighbour_lift_m=config.clutter.neighbour_lift_m,
    )


def image_record(scene: ObjectScene, view: RenderedView, labels: VerifiedLabels) -> dict:
    """The ``info.json`` fields of a labelled view (without ``image_id`` and ``wall_s``); a
    clutter image's ``family`` and ``category`` join its objects', and it adds its
    ``arrangement`` and the ``in_scene`` objects with their poses."""
    record: dict = {
        "object": scene.name,
        "family": OBJECT_SEPARATOR.join(r["family"] for r in scene.records),
        "category": OBJECT_SEPARATOR.join(r["category"] for r in scene.records),
        "object_pose": {
            "position_m": _rounded(view.position_m),
            "quat_wxyz": _rounded(view.quat_wxyz),
        },
    }
    if view.arrangement is not None:
        record["arrangement"] = view.arrangement
        record["in_scene"] = [
            {
                "object": scene.names[index],
                "position_m": _rounded(position),
                "quat_wxyz": _rounded(quat),
                "candidates": int(np.sum(view.owners == k)),
            }
            for k, (index, (position, quat)) in enumerate(
                zip(view.objects, view.poses, strict=True)
            )
        ]
    return {
        **record,
        "variation": view.variation.as_dict(),
        "n_candidates": labels.n_candidates,
        "n_tried": labels.n_tried,
        "n_positive": int(len(labels.positives)),
        "n_negative": int(len(labels.negatives)),
        "failures": labels.failures,
        "sim_time_s": round(labels.sim_time_s, 3),
        "render_s": round(view.render_s, 4),
    }


def write_image_info(images_dir: Path, image_id: int, info: dict) -> None:
    """Write image ``image_id``'s ``info.json``: last and whole, as it marks the image done."""
    path = images_dir / f"{sample_stem(image_id)}info.json"
    write_text_atomically(path, json.dumps(info) + "\n")


@dataclass(frozen=True)
class GenerateImage:
    """The job of :func:`generate_dataset`: render, label and write one image."""

    seed: int
    config: DatasetConfig
    images_dir: Path

    def progress(self, records: list[dict]) -> str:
        return labelling_progress(records)

    def __call__(self, scene: ObjectScene, image_id: int) -> dict:
        """Write image ``image_id`` (all five files); returns its info record."""
        clock = time.perf_counter()
        view = render_view(scene, self.seed, image_id, self.config)
        labels = verify_view(scene, view, self.config)
        write_sample(
            self.images_dir,
            image_id,
            view.frame.rgb,
            view.depth_m,
            labels.positives,
            labels.negatives,
            object_id=scene.name,
            description=OBJECT_SEPARATOR.join(r["family"] for r in scene.records),
        )
        info = {"image_id": image_id, **image_record(scene, view, labels)}
        info["wall_s"] = round(time.perf_counter() - clock, 4)
        write_image_info(self.images_dir, image_id, info)
        return info


# --- workers ----------------------------------------------------------------------------------


class ImageJob(Protocol):
    """Work done on each of some dataset images in a worker process (picklable, e.g. a
    frozen dataclass): ``job(scene, image_id)`` returns the image's record, and
    ``job.progress(records)`` says in a few words what the records so far hold."""

    def __call__(self, scene: ObjectScene, image_id: int) -> dict: ...

    def progress(self, records: list[dict]) -> str: ...


def labelling_progress(records: list[dict]) -> str:
    """The progress note of jobs that label images: candidates tried and kept per image."""
    n = max(len(records), 1)
    tried = sum(r["n_tried"] for r in records) / n
    kept = sum(r["n_positive"] for r in records) / n
    return f"{tried:.1f} candidates tried / {kept:.1f} kept per image"


#: What a worker process needs: (config, library, job), set by :func:`_init_worker`.
_JOB: dict = {}


def _init_worker(config: DatasetConfig, library: TrainingLibrary, job: ImageJob) -> None:
    _JOB.update(config=config, library=library, job=job, scene=None)
    cv2.setNumThreads(1)


def _run_task(task: tuple[str, list[int]]) -> list[dict]:
    """Run the job on images ``task[1]`` of object ``task[0]`` in this process."""
    name, image_ids = task
    scene = _JOB["scene"]
    if scene is None or scene.name != name:
        if scene is not None:
            scene.close()
        scene = _JOB["scene"] = ObjectScene(_JOB["library"], name, _JOB["config"])
    return [_JOB["job"](scene, i) for i in image_ids]


def run_image_jobs(
    job: ImageJob,
    image_objects: dict[int, str],
    library: TrainingLibrary,
    config: DatasetConfig,
    workers: int,
    log: Callable[[str], None],
    command: str = "dataset",
) -> list[dict]:
    """Run ``job`` on every image of ``image_objects`` (image number -> its object), in
    ``workers`` processes (each with its own renderer and one scene at a time), logging
    progress lines that start with ``command``; returns the records, by image number."""
    todo: dict[str, list[int]] = defaultdict(list)
    for i in sorted(image_objects):
        todo[image_objects[i]].append(i)
    n_todo = len(image_objects)
    if workers == 1:
        _init_worker(config, library, job)
        try:
            records = _report_progress(job, map(_run_task, _tasks(todo)), n_todo, log, command)
        finally:
            if _JOB.get("scene") is not None:
                _JOB["scene"].close()
                _JOB["scene"] = None
    else:
        context = multiprocessing.get_context("spawn")
        initargs = (config, library, job)
        with context.Pool(workers, initializer=_init_worker, initargs=initargs) as pool:
            results = pool.imap_unordered(_run_task, _tasks(todo))
            records = _report_progress(job, results, n_todo, log, command)
    return sorted(records, key=lambda r: r["image_id"])


def _tasks(todo: dict[str, list[int]]) -> list[tuple[str, list[int]]]:
    tasks = [
        (name, ids[k : k + IMAGES_PER_TASK])
        for name, ids in todo.items()
        for k in range(0, len(ids), IMAGES_PER_TASK)
    ]
    return sorted(tasks, key=lambda t: t[1][0])


# --- the dataset -------------------------------------------------------------------------------


def settings_record(seed: int, config: DatasetConfig) -> dict:
    """The settings that define the images (a re-run must match them). Without clutter
    images they hold no clutter fields: a dataset made before clutter existed keeps its
    settings."""
    record = json.loads(json.dumps(dataclasses.asdict(config)))
    if config.clutter.fraction == 0.0:
        del record["clutter"]
    return {"seed": int(seed), "config": record}


def software_versions() -> dict[str, str]:
    return {
        "simgrasp": __version__,
        "git": git_revision() or "unknown",
        "python": platform.python_version(),
        "mujoco": mujoco.__version__,
        "numpy": np.__version__,
        "trimesh": trimesh.__version__,
        "opencv": cv2.__version__,
    }


def held_out_splits(
    library: TrainingLibrary, image_objects: dict[int, str], splits: SplitConfig
) -> dict:
    """Object-wise and image-wise test splits.

    ``object_test_objects``: ``round(fraction x n)`` instances of each family (at least one
    where the family has two or more), drawn with ``splits.seed``; all their images (a
    clutter image with any of them among its objects too) are the object-wise test set
    ``object_test_images``. Of the remaining images,
    ``image_test_fraction`` are the image-wise test set ``image_test_images`` (their objects
    also appear in training); the rest are ``train_images``.
    """
    rng = np.random.default_rng(splits.seed)
    by_family: dict[str, list[str]] = defaultdict(list)
    for record in library.records:
        by_family[record["family"]].append(record["name"])
    held_out: list[str] = []
    for family in sorted(by_family):
        names = by_family[family]
        n = round(splits.object_test_fraction * len(names))
        n = max(n, 1) if len(names) >= 2 and splits.object_test_fraction > 0 else n
        held_out += [str(x) for x in rng.choice(names, size=n, replace=False)]
    held = set(held_out)
    ids = sorted(image_objects)
    object_test = [i for i in ids if held & set(scene_objects(image_objects[i]))]
    rest = np.array([i for i in ids if not held & set(scene_objects(image_objects[i]))], dtype=int)
    n_image_test = round(splits.image_test_fraction * len(rest))
    image_test = sorted(int(i) for i in rng.choice(rest, size=n_image_test, replace=False))
    image_test_set = set(image_test)
    return {
        "seed": splits.seed,
        "object_test_fraction": splits.object_test_fraction,
        "image_test_fraction": splits.image_test_fraction,
        "object_test_objects": sorted(held_out),
        "object_test_images": object_test,
        "image_test_images": image_test,
        "train_images": [int(i) for i in rest if int(i) not in image_test_set],
    }


def _check_settings(path: Path, settings: dict) -> None:
    if not path.is_file():
        return
    previous = json.loads(path.read_text()).get("settings")
    if previous != settings:
        raise UserError(
            f"{path.parent} holds a dataset generated with other settings (seed "
            f"{previous.get('seed') if previous else '?'}, see {path.name}); re-run with the "
            "same --seed, --objects, --candidates and --clutter to resume it, or choose a new --out"
        )


def read_generation(dataset_dir: Path) -> dict:
    """The ``generation.json`` record of the dataset under ``dataset_dir``."""
    path = Path(dataset_dir) / GENERATION_FILE
    try:
        return json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as error:
        raise UserError(f"--data: cannot read {path}: {error}") from None


def dataset_config(generation: dict) -> DatasetConfig:
    """This revision's :class:`DatasetConfig` that made a dataset (from its
    ``generation.json`` record); UserError when the record's settings are not this
    revision's defaults with its object count and candidate cap."""
    settings = generation.get("settings", {})
    try:
        stored = settings["config"]
        defaults = DatasetConfig()
        config = dataclasses.replace(
            defaults,
            n_objects=int(stored["n_objects"]),
            clutter=ClutterImages(float(stored.get("clutter", {}).get("fraction", 0.0))),
            verification=dataclasses.replace(
                defaults.verification,
                max_candidates=int(stored["verification"]["max_candidates"]),
            ),
        )
    except (KeyError, TypeError, ValueError):
        raise UserError("generation.json holds no dataset settings") from None
    if settings_record(int(settings.get("seed", 0)), config) != settings:
        revision = generation.get("software", {}).get("git", "unknown")
        raise UserError(
            "the dataset was generated with settings other than this revision's defaults; "
            f"use the revision that made it (its generation.json names {revision})"
        )
    return config


def listed_image_objects(
    generation: dict, image_ids: Iterable[int], dataset_dir: Path
) -> dict[int, str]:
    """Image number -> object name for ``image_ids`` (in ascending order) of the dataset under
    ``dataset_dir`` whose ``generation.json`` record is ``generation``; UserError naming the
    listed images it does not hold."""
    names = generation.get("image_objects", {})
    ids = sorted({int(i) for i in image_ids})
    unknown = [i for i in ids if str(i) not in names]
    if unknown:
        raise UserError(
            f"{len(unknown)} of the listed images are not in the dataset under {dataset_dir}, "
            f"e.g. {unknown[0]}"
        )
    return {i: names[str(i)] for i in ids}


def open_library(
    out_dir: Path, seed: int, config: DatasetConfig, workers: int, log: Callable[[str], None]
) -> TrainingLibrary:
    """The training library of a dataset under ``out_dir``, building what is missing in
    ``workers`` processes."""
    instances = plan_library(seed, config.n_objects)

    def library_progress(done: int, total: int) -> None:
        if done == total or done % 20 == 0:
            log(f"dataset: built {done}/{total} training objects")

    if workers == 1:
        return build_training_library(out_dir / OBJECTS_DIR, instances, map, library_progress)
    with multiprocessing.get_context("spawn").Pool(workers) as pool:
        return build_training_library(out_dir / OBJECTS_DIR, instances, pool.imap, library_progress)


def generate_dataset(
    out_dir: Path,
    n_images: int,
    seed: int,
    workers: int = 1,
    config: DatasetConfig = DatasetConfig(),
    splits: SplitConfig = SplitConfig(),
    log: Callable[[str], None] = print,
) -> dict:
    """Write (or complete) a dataset of images ``0 .. n_images - 1`` under ``out_dir``;
    returns the ``generation.json`` record.

    Resumable: finished images (:func:`image_done`) and built objects are kept. ``workers``
    processes share the work, each with its own renderer; the images do not depend on it.
    """
    if n_images < 1 or workers < 1:
        raise UserError(f"need --images >= 1 and --workers >= 1, got {n_images} and {workers}")
    out_dir = Path(out_dir).resolve()  # MuJoCo resolves relative mesh paths against the scene
    images_dir = out_dir / IMAGES_DIR
    images_dir.mkdir(parents=True, exist_ok=True)
    settings = settings_record(seed, config)
    generation_path = out_dir / GENERATION_FILE
    _check_settings(generation_path, settings)
    generation_path.write_text(json.dumps({"settings": settings}, indent=2) + "\n")

    start = time.perf_counter()
    library = open_library(out_dir, seed, config, workers, log)
    names = library.names()
    image_objects = {i: image_object(seed, i, names, config) for i in range(n_images)}
    todo = {i: name for i, name in image_objects.items() if not image_done(images_dir, i)}
    n_todo = len(todo)
    log(f"dataset: {n_images - n_todo} of {n_images} images already done, {n_todo} to go")
    run_image_jobs(GenerateImage(seed, config, images_dir), todo, library, config, workers, log)

    infos = [
        json.loads((images_dir / f"{sample_stem(i)}info.json").read_text()) for i in range(n_images)
    ]
    (out_dir / IMAGE_LOG).write_text("".join(json.dumps(info) + "\n" for info in infos))
    record = {
        "settings": settings,
        "n_images": n_images,
        "software": software_versions(),
        "totals": _totals(infos),
        "throughput": {
            "workers": workers,
            "images_this_run": n_todo,
            "wall_s_this_run": round(time.perf_counter() - start, 1),
        },
        "image_objects": {str(i): image_objects[i] for i in range(n_images)},
        "splits": held_out_splits(library, image_objects, splits),
    }
    generation_path.write_text(json.dumps(record, indent=2) + "\n")
    return record


def _totals(infos: list[dict]) -> dict:
    failures: Counter[str] = Counter()
    for info in infos:
        failures.update(info["failures"])
    n = max(len(infos), 1)
    return {
        "images": len(infos),
        "objects": len({info["object"] for info in infos}),
        "candidates_tried": sum(info["n_tried"] for info in infos),
        "positives": sum(info["n_positive"] for info in infos),
        "negatives": sum(info["n_negative"] for info in infos),
        "images_without_positives": sum(info["n_positive"] == 0 for info in infos),
        "mean_tried_per_image": round(sum(info["n_tried"] for info in infos) / n, 2),
        "mean_positives_per_image": round(sum(info["n_positive"] for info in infos) / n, 2),
        "clutter_images": dict(
            sorted(Counter(info["arrangement"] for info in infos if "arrangement" in info).items())
        ),
        "failures": dict(sorted(failures.items())),
    }


def _report_progress(
    job: ImageJob,
    results: Iterable[list[dict]],
    n_todo: int,
    log: Callable[[str], None],
    command: str,
) -> list[dict]:
    start = last = time.perf_counter()
    records: list[dict] = []
    for batch in results:
        records += batch
        now = time.perf_counter()
        if now - last >= 10.0 or len(records) == n_todo:
            last = now
            rate = len(records) / max(now - start, 1e-9) * 60.0
            eta_min = (n_todo - len(records)) / max(rate, 1e-9)
            log(
                f"{command}: {len(records)}/{n_todo} images, {rate:.1f} images/min, "
                f"{job.progress(records)}, eta {eta_min:.0f} min"
            )
    return records
