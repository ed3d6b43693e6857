"""One grasp trial, from a seed to one row of ``trials.jsonl``.

The path (``shared/ARCHITECTURE.md``): spawn the object (seeded) and let it settle; render
RGB-D from the head camera; apply the depth-sensor model; the policy proposes rectangles;
the paper's selection picks one; the rectangle becomes a 3D grasp in the camera frame; the
*estimated* calibration maps it to the robot frame; mink IK executes it; the execution layer
judges the outcome; Det./Tr. is the rectangle metric against this view's ground truth.

Trial ``i`` of an object depends only on its own seed (:func:`trial_seed`): the world is
reset completely before each trial, so it is the same whichever trials ran before it.
"""

from __future__ import annotations

import time
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import imageio.v2 as imageio
import mujoco
import numpy as np

from simgrasp.analysis.media import VideoRecorder, draw_grasps
from simgrasp.control import build_arm_world
from simgrasp.control.execution import ExecutionConfig, execute_grasp
from simgrasp.grasp.lifting import GraspPointConfig, NoDepthError, grasp_from_rectangle
from simgrasp.grasp.outcome import Failure
from simgrasp.grasp.rectangle import Detections, GraspRectangle, rectangle_metric
from simgrasp.grasp.selection import CANDIDATE_SCORE, select_grasp
from simgrasp.policies.base import Policy, View
from simgrasp.sim.calibration import Calibration
from simgrasp.sim.camera import RGBDCamera
from simgrasp.sim.candidate_cache import cached_object_grasp_candidates, default_cache_dir
from simgrasp.sim.depth_sensor import sense
from simgrasp.sim.grasp_labels import (
    LabelConfig,
    ObjectGraspCandidates,
    ground_truth_rectangles,
)
from simgrasp.sim.objects.asset import ObjectAsset
from simgrasp.sim.robot import HEAD_CAMERA, SIDE_CAMERA
from simgrasp.sim.world import WorldConfig


def trial_seed(run_seed: int, object_name: str, trial: int) -> int:
    """The seed of trial ``trial`` of ``object_name`` in a run seeded ``run_seed``."""
    sequence = np.random.SeedSequence([int(run_seed), zlib.crc32(object_name.encode()), int(trial)])
    return int(sequence.generate_state(1, dtype=np.uint32)[0])


#: The robot frame's downward direction: approaches are limited to a cone around it.
DOWN = np.array([0.0, 0.0, -1.0])


@dataclass(frozen=True)
class TrialConfig:
    """Everything a trial needs besides the object, the policy and the seed.

    The grasp vector (the mean surface normal) is first turned so that the jaw axis is level
    (both fingertips at one height: a thin object on the table is reached by both), then
    toward straight down until it is at most ``max_approach_tilt_deg`` from it, as a
    robot's planner clips it to a cone it executes reliably.
    """

    depth_sensor: str = "ideal"
    max_approach_tilt_deg: float = 15.0
    world: WorldConfig = field(default_factory=WorldConfig)
    labels: LabelConfig = field(default_factory=LabelConfig)
    grasp_point: GraspPointConfig = field(default_factory=GraspPointConfig)
    execution: ExecutionConfig = field(default_factory=ExecutionConfig)


class ObjectSession:
    """The world, camera and ground-truth candidates of one object, reused across its trials.

    With ``media_dir``, each trial also saves its view with the grasps drawn
    (``<object>_<trial>_grasps.png``) and a side-camera video (``<object>_<trial>.mp4``).
    """

    def __init__(
        self, asset: ObjectAsset, config: TrialConfig, media_dir: Path | None = None
    ) -> None:
        self.asset = asset
        self.world = build_arm_world(asset, config.world)
        size = config.world.image_size_px
        self.camera = RGBDCamera(self.world.model, HEAD_CAMERA, size, size)
        self.media_dir = media_dir
        self.video = VideoRecorder(self.world.model, SIDE_CAMERA) if media_dir else None
        self.candidates: ObjectGraspCandidates = cached_object_grasp_candidates(
            asset.visual_mesh, zlib.crc32(asset.name.encode()), config.labels, default_cache_dir()
        )

    def media_path(self, trial: int, suffix: str) -> Path:
        assert self.media_dir is not None
        self.media_dir.mkdir(parents=True, exist_ok=True)
        return self.media_dir / f"{self.asset.name}_{trial:03d}{suffix}"

    def close(self) -> None:
        self.camera.close()
        if self.video is not None:
            self.video.close()


def _rounded(values: np.ndarray, digits: int = 6) -> list[float]:
    return [round(float(v), digits) for v in np.asarray(values).ravel()]


def base_row(
    asset: ObjectAsset,
    trial: int,
    seed: int,
    policy_name: str,
    config: TrialConfig,
    calibration: Calibration,
) -> dict[str, Any]:
    """The fields every trial row has, filled for a trial that has not succeeded (yet)."""
    return {
        "object": asset.name,
        "category": asset.category,
        "split": asset.split,
        "trial": trial,
        "seed": seed,
        "policy": policy_name,
        "depth_sensor": config.depth_sensor,
        "calibration_residual_mm": round(1000 * calibration.residual_m, 4),
        "success": False,
        "detection_ok": None,
        "failure": None,
        "grasp": None,
        "score": None,
        "n_ground_truth": 0,
        "timings": {},
    }


def run_trial(
    session: ObjectSession,
    trial: int,
    seed: int,
    policy_name: str,
    policy: Policy,
    calibration: Calibration,
    config: TrialConfig,
) -> dict[str, Any]:
    """Run one trial and return its row (see the README for the fields)."""
    asset, world = session.asset, session.world
    spawn_rng, sensor_rng, policy_rng = (
        np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(3)
    )
    row = base_row(asset, trial, seed, policy_name, config, calibration)
    timings: dict[str, float] = {}
    clock = time.perf_counter()

    def lap(phase: str) -> None:
        nonlocal clock
        now = time.perf_counter()
        timings[phase] = round(now - clock, 6)
        clock = now

    world.reset()
    position, quat = world.spawn_object(spawn_rng)
    row["object_pose"] = {"position_m": _rounded(position), "quat_wxyz": _rounded(quat)}
    lap("settle")

    frame = session.camera.capture(world.data)
    depth_m = sense(frame, world, config.depth_sensor, sensor_rng)
    gt_rects, gt_scores = ground_truth_rectangles(
        session.candidates, world.T_world_object(), world.table_height_m, frame, config.labels
    )
    row["n_ground_truth"] = int(len(gt_rects))
    lap("render")

    view = View(frame.rgb, depth_m, frame.intrinsics, gt_rects, gt_scores)
    try:
        detections: Detections = policy(view, policy_rng)
    except Exception as error:  # noqa: BLE001 - the policy's fault, recorded in its row
        row["error"] = f"{type(error).__name__}: {error}"
        return _finish(row, Failure.POLICY_ERROR, timings)
    lap("policy")
    if not (np.all(np.isfinite(detections.rects)) and np.all(np.isfinite(detections.scores))):
        row["error"] = "the policy returned a rectangle or score that is not finite"
        return _finish(row, Failure.POLICY_ERROR, timings)
    if len(detections) == 0:
        return _finish(row, Failure.NO_CANDIDATE, timings)

    chosen = select_grasp(detections.rects, detections.scores)
    rect = detections.rects[chosen]
    row["grasp"] = GraspRectangle.from_array(rect).as_dict()
    row["score"] = round(float(detections.scores[chosen]), 6)
    row["detection_ok"] = bool(rectangle_metric(rect, gt_rects)) if len(gt_rects) else None
    if session.media_dir is not None:
        shown = np.flatnonzero(detections.scores > CANDIDATE_SCORE)
        shown = np.union1d(shown, [chosen])
        drawn = draw_grasps(
            frame.rgb, detections.rects[shown], int(np.flatnonzero(shown == chosen)[0])
        )
        imageio.imwrite(session.media_path(trial, "_grasps.png"), drawn)

    try:
        up_camera = -calibration.T_robot_camera[:3, :3].T @ DOWN
        grasp_camera = grasp_from_rectangle(
            rect, depth_m, frame.intrinsics, config.grasp_point, up_camera
        )
    except NoDepthError:
        return _finish(row, Failure.NO_DEPTH, timings)
    if not grasp_camera.is_finite():
        return _finish(row, Failure.NO_GRASP_POSE, timings)
    grasp_robot = (
        grasp_camera.transformed(calibration.T_robot_camera)
        .with_level_jaw(DOWN)
        .with_tilt_limit(DOWN, np.deg2rad(config.max_approach_tilt_deg))
    )
    if not grasp_robot.is_finite():
        return _finish(row, Failure.NO_GRASP_POSE, timings)
    row["grasp_pose_robot"] = grasp_robot.as_dict()
    lap("grasp_point")

    try:
        result = execute_grasp(world, grasp_robot, config.execution, recorder=session.video)
    except (mujoco.FatalError, FloatingPointError, ValueError) as error:
        row["error"] = f"{type(error).__name__}: {error}"
        return _finish(row, Failure.PHYSICS_ERROR, timings)
    if session.video is not None:
        session.video.save(session.media_path(trial, ".mp4"))
    execution = result.as_dict()
    row["success"] = bool(execution.pop("success"))
    execution.pop("failure")
    timings.update({f"execute_{k}": v for k, v in execution.pop("phase_timings_s").items()})
    row["execution"] = execution
    return _finish(row, result.failure, timings)


def _finish(row: dict[str, Any], failure: Failure | None, timings: dict[str, float]) -> dict:
    row["failure"] = None if failure is None else failure.value
    row["success"] = bool(row["success"]) and failure is None
    timings["total"] = round(sum(timings.values()), 6)
    row["timings"] = timings
    return row
