"""A detector's rectangles executed in the scenes of a simulated dataset's images.

The rectangle metric asks whether a top-1 prediction matches a label; a simulated dataset
can also ask whether it *works* (as Jacquard's simulated grasp trials do). Each image's
scene is re-rendered exactly (:func:`~simgrasp.datagen.sim_dataset.render_view`), the
rectangle is lifted from the image's sensed depth as a benchmark trial lifts it
(:func:`~simgrasp.grasp.lifting.robot_grasp`: grasp point, approach along the surface
normal, levelled jaw, opening plus margin) through the camera's true pose (a dataset has no
calibration error), and the free gripper that verified the labels executes it on the object
at rest. In a clutter image it is executed as its labels were verified: on the object it aims
at (:func:`~simgrasp.bench.trial.target_object`: the one seen most inside the rectangle), the
neighbours in place, a grasp that lifts one being a failure. The record says whether it held
and, if not, why (a :class:`~simgrasp.grasp.outcome.Failure`, ``no_depth`` or
``no_grasp_pose`` included), and in a clutter image the ``target``.

Frames: rectangles in the image's pixels; grasps in the world frame.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from simgrasp.bench.trial import target_object
from simgrasp.data.cornell import sample_stem
from simgrasp.datagen.sim_dataset import (
    IMAGES_DIR,
    DatasetConfig,
    ObjectScene,
    RenderedView,
    dataset_config,
    listed_image_objects,
    open_library,
    read_generation,
    render_view,
    run_image_jobs,
)
from simgrasp.errors import UserError
from simgrasp.grasp.lifting import (
    MAX_APPROACH_TILT_DEG,
    DepthSurface,
    GraspPointConfig,
    robot_grasp,
)
from simgrasp.grasp.outcome import Failure
from simgrasp.grasp.pose import GraspPose


@dataclass(frozen=True)
class RectangleTrial:
    """The job of :func:`simulate_rectangles`: execute one image's rectangle.

    Attributes:
        seed: the dataset's seed.
        config: the dataset's settings.
        rects: image number -> rectangle ``(x, y, w, h, theta_deg)`` [px, deg].
        images_dir: the dataset's ``images/`` (the sensed depth the rectangle came from).
        grasp_point: how a rectangle is lifted (a benchmark trial's default).
        max_tilt_deg: the approach cone's half-angle [deg] (a benchmark trial's default).
    """

    seed: int
    config: DatasetConfig
    rects: dict[int, tuple[float, ...]]
    images_dir: Path
    grasp_point: GraspPointConfig = GraspPointConfig()
    max_tilt_deg: float = MAX_APPROACH_TILT_DEG

    def progress(self, records: list[dict]) -> str:
        return f"{sum(r['holds'] for r in records)} of {len(records)} held"

    def __call__(self, scene: ObjectScene, image_id: int) -> dict:
        view = render_view(scene, self.seed, image_id, self.config)
        lift = lifted_rectangles(
            view, self.images_dir, image_id, self.grasp_point, self.max_tilt_deg
        )
        rect = np.asarray(self.rects[image_id], dtype=np.float64)
        outcome = execute_rectangle(scene, view, lift, rect, self.config)
        return {"image_id": image_id, **outcome}


def execute_rectangle(
    scene: ObjectScene,
    view: RenderedView,
    lift: Callable[[np.ndarray], GraspPose | Failure],
    rect: np.ndarray,
    config: DatasetConfig,
) -> dict:
    """Execute rectangle ``rect (5,)`` [px, deg] of ``view`` lifted by ``lift``
    (:func:`lifted_rectangles`): ``holds``, ``failure`` (None when it held) and, in a clutter
    image, the ``target`` object's name. Each execution starts from the view's objects at
    rest, so the outcome depends on the rectangle alone."""
    grasp = lift(rect)
    if isinstance(grasp, Failure):
        return {"holds": False, "failure": grasp.value}
    # On the object it aims at, any neighbours in place, as the labels were verified (a
    # one-object image's object is the only one).
    aimed = target_object(rect, view.frame, scene.world, view.objects, grasp.position_m)
    result = scene.gripper_for(view.objects).try_grasp_in_scene(
        view.poses, view.objects.index(aimed), grasp, config.clutter.neighbour_lift_m
    )
    failure = None if result.failure is None else result.failure.value
    record = {"holds": bool(result.success), "failure": failure}
    if view.arrangement is not None:
        record["target"] = scene.names[aimed]
    return record


def lifted_rectangles(
    view: RenderedView,
    images_dir: Path,
    image_id: int,
    grasp_point: GraspPointConfig = GraspPointConfig(),
    max_tilt_deg: float = MAX_APPROACH_TILT_DEG,
) -> Callable[[np.ndarray], GraspPose | Failure]:
    """How rectangles ``(5,)`` of image ``image_id`` become world-frame grasps: lifted from
    the image's sensed depth (``images_dir``'s ``d.tiff``) as a benchmark trial lifts them
    (:func:`~simgrasp.grasp.lifting.robot_grasp`), through the camera's true pose ``view``."""
    depth_path = images_dir / f"{sample_stem(image_id)}d.tiff"
    depth_m = cv2.imread(str(depth_path), cv2.IMREAD_UNCHANGED)
    if depth_m is None:
        raise UserError(f"cannot read {depth_path}")
    surface = DepthSurface.of(depth_m, view.frame.intrinsics, grasp_point)  # once an image
    T_world_camera = view.frame.T_world_camera  # the world frame as the robot's, the true pose

    def lift(rect: np.ndarray) -> GraspPose | Failure:
        return robot_grasp(rect, surface, T_world_camera, max_tilt_deg)

    return lift


def simulate_rectangles(
    dataset_dir: Path,
    rects: dict[int, tuple[float, ...]],
    workers: int = 1,
    log: Callable[[str], None] = print,
) -> list[dict]:
    """Execute ``rects`` (image number -> rectangle) in the scenes of the dataset under
    ``dataset_dir``; one record per image (``image_id``, ``holds``, ``failure``), by image
    number."""
    dataset_dir = Path(dataset_dir).resolve()
    generation = read_generation(dataset_dir)
    config, seed = dataset_config(generation), int(generation["settings"]["seed"])
    image_objects = listed_image_objects(generation, rects, dataset_dir)
    library = open_library(dataset_dir, seed, config, 1, log)
    job = RectangleTrial(seed, config, dict(rects), dataset_dir / IMAGES_DIR)
    return run_image_jobs(job, image_objects, library, config, workers, log, command="simulate")
