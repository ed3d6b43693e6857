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

import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import imageio.v2 as imageio
import numpy as np

from simgrasp.analysis.media import VideoRecorder, draw_grasps
from simgrasp.analysis.record import TrialRecord
from simgrasp.control.arm_scene import ArmScene
from simgrasp.control.execution import ExecutionConfig, execute_grasp
from simgrasp.grasp.lifting import GraspPointConfig, NoDepthError, grasp_from_rectangle
from simgrasp.grasp.outcome import Failure
from simgrasp.grasp.pose import GraspPose
from simgrasp.grasp.rectangle import Detections, GraspRectangle, rectangle_metric
from simgrasp.grasp.selection import CANDIDATE_SCORE, select_grasp
from simgrasp.phase_timer import PhaseTimer
from simgrasp.policies.base import Policy, View
from simgrasp.sim.calibration import Calibration
from simgrasp.sim.camera import CameraIntrinsics
from simgrasp.sim.candidate_cache import cached_object_grasp_candidates, default_cache_dir
from simgrasp.sim.depth_sensor import sense
from simgrasp.sim.grasp_labels import (
    LabelConfig,
    ObjectGraspCandidates,
    ground_truth_rectangles,
)
from simgrasp.sim.objects.asset import ObjectAsset
from simgrasp.sim.robot import SIDE_CAMERA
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


class ObjectSession(ArmScene):
    """An object's :class:`~simgrasp.control.arm_scene.ArmScene` and its ground-truth grasp
    candidates, reused across its trials.

    With ``media_dir``, each trial also saves its view with the grasps drawn
    (``<object>_<trial>_grasps.png``) and a side-camera video (``<object>_<trial>.mp4``).
    """

    def __init__(
        self, asset: ObjectAsset, config: TrialConfig, media_dir: Path | None = None
    ) -> None:
        super().__init__(asset, config.world)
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
        super().close()
        if self.video is not None:
            self.video.close()


def _rounded(values: np.ndarray, digits: int = 6) -> list[float]:
    return [round(float(v), digits) for v in np.asarray(values).ravel()]


def trial_header(
    asset: ObjectAsset,
    trial: int,
    seed: int,
    policy_name: str,
    config: TrialConfig,
    calibration: Calibration,
) -> dict[str, Any]:
    """The :class:`TrialRecord` fields that say which trial this is, known before it runs."""
    return {
        "object": asset.name,
        "category": asset.category,
        "split": asset.split,
        "trial": trial,
        "seed": seed,
        "policy": policy_name,
        "depth_sensor": config.depth_sensor,
        "calibration_residual_mm": round(1000 * calibration.residual_m, 4),
    }


def run_trial(
    session: ObjectSession,
    trial: int,
    seed: int,
    policy_name: str,
    policy: Policy,
    calibration: Calibration,
    config: TrialConfig,
) -> TrialRecord:
    """Run one trial and return its record."""
    asset, world = session.asset, session.world
    spawn_rng, sensor_rng, policy_rng = (
        np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(3)
    )
    row: dict[str, Any] = trial_header(asset, trial, seed, policy_name, config, calibration)
    timer = PhaseTimer()

    def finish(failure: Failure | None, **outcome: Any) -> TrialRecord:
        return TrialRecord(**row, **outcome, failure=failure, timings=_with_total(timer.rounded()))

    world.reset()
    position, quat = world.spawn_object(spawn_rng)
    row["object_pose"] = {"position_m": _rounded(position), "quat_wxyz": _rounded(quat)}
    timer.lap("settle")

    frame = session.camera.capture(world.data)
    depth_m = sense(frame, world, config.depth_sensor, sensor_rng)
    gt_rects, gt_scores = ground_truth_rectangles(
        session.candidates, world.T_world_object(), world.table_height_m, frame, config.labels
    )
    row["n_ground_truth"] = int(len(gt_rects))
    timer.lap("render")

    view = View(frame.rgb, depth_m, frame.intrinsics, gt_rects, gt_scores)
    try:
        detections: Detections = policy(view, policy_rng)
    except Exception as error:  # noqa: BLE001 - the policy's fault, recorded in its row
        return finish(Failure.POLICY_ERROR, error=f"{type(error).__name__}: {error}")
    timer.lap("policy")
    if not (np.all(np.isfinite(detections.rects)) and np.all(np.isfinite(detections.scores))):
        return finish(
            Failure.POLICY_ERROR,
            error="the policy returned a rectangle or score that is not finite",
        )
    if len(detections) == 0:
        return finish(Failure.NO_CANDIDATE)

    chosen = select_grasp(detections.rects, detections.scores)
    rect = detections.rects[chosen]
    row["grasp"] = GraspRectangle.from_array(rect).as_dict()
    row["score"] = round(float(detections.scores[chosen]), 6)
    row["detection_ok"] = bool(rectangle_metric(rect, gt_rects)) if len(gt_rects) else None
    if session.media_dir is not None:
        _save_grasp_picture(session, trial, frame.rgb, detections, chosen)

    grasp_robot = robot_grasp(rect, depth_m, frame.intrinsics, calibration, config)
    if isinstance(grasp_robot, Failure):
        return finish(grasp_robot)
    row["grasp_pose_robot"] = grasp_robot.as_dict()
    timer.lap("grasp_point")

    # execute_grasp turns a simulator error into ``physics_error``; anything else escapes to
    # the runner's one error boundary (``trial_error``).
    result = execute_grasp(world, grasp_robot, config.execution, recorder=session.video)
    if session.video is not None:
        session.video.save(session.media_path(trial, ".mp4"))
    execution = result.as_dict()
    execution.pop("success")
    execution.pop("failure")
    for phase, seconds in execution.pop("phase_timings_s").items():
        timer.seconds[f"execute_{phase}"] = seconds
    return finish(result.failure, success=result.success, execution=execution)


def robot_grasp(
    rect: np.ndarray,
    depth_m: np.ndarray,
    intrinsics: CameraIntrinsics,
    calibration: Calibration,
    config: TrialConfig,
) -> GraspPose | Failure:
    """The rectangle ``rect`` (5,) lifted to a 3D grasp in the robot frame through the
    *estimated* calibration, its jaw levelled and its approach limited to
    ``max_approach_tilt_deg`` from straight down; or why it cannot be (``no_depth``,
    ``no_grasp_pose``)."""
    up_camera = -calibration.T_robot_camera[:3, :3].T @ DOWN
    try:
        grasp_camera = grasp_from_rectangle(
            rect, depth_m, intrinsics, config.grasp_point, up_camera
        )
    except NoDepthError:
        return Failure.NO_DEPTH
    if not grasp_camera.is_finite():
        return Failure.NO_GRASP_POSE
    grasp = (
        grasp_camera.transformed(calibration.T_robot_camera)
        .with_level_jaw(DOWN)
        .with_tilt_limit(DOWN, np.deg2rad(config.max_approach_tilt_deg))
    )
    return grasp if grasp.is_finite() else Failure.NO_GRASP_POSE


def _save_grasp_picture(
    session: ObjectSession, trial: int, rgb: np.ndarray, detections: Detections, chosen: int
) -> None:
    """The view with its candidates (score > 0.5) and the chosen rectangle drawn."""
    shown = np.union1d(np.flatnonzero(detections.scores > CANDIDATE_SCORE), [chosen])
    drawn = draw_grasps(rgb, detections.rects[shown], int(np.flatnonzero(shown == chosen)[0]))
    imageio.imwrite(session.media_path(trial, "_grasps.png"), drawn)


def _with_total(timings: dict[str, float]) -> dict[str, float]:
    return {**timings, "total": round(sum(timings.values()), 6)}
