"""One grasp trial, from a seed to one row of ``trials.jsonl``.

The path (``shared/ARCHITECTURE.md``): spawn the object (seeded) and let it settle; render
RGB-D from the head camera; apply the depth-sensor model; the policy proposes rectangles;
the paper's selection picks one; the rectangle becomes a 3D grasp in the camera frame; the
*estimated* calibration maps it to the robot frame; mink IK executes it; the execution layer
judges the outcome; Det./Tr. is the rectangle metric against this view's ground truth.

Trial ``i`` of an object depends only on its own seed (:func:`trial_seed`): the world is
reset completely before each trial, so it is the same whichever trials ran before it.

Everything after the object has settled is one *grasp attempt* (:func:`grasp_attempt`): a
single-object trial is one attempt; a clutter scene (:mod:`simgrasp.bench.clutter`) runs
attempts until its table is clear. With several objects on the table, the one an attempt is
judged on is its *target*: the object most seen inside the executed rectangle
(:func:`target_object`).
"""

from __future__ import annotations

import sys
import tempfile
import zlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import cv2
import imageio.v2 as imageio
import numpy as np

from simgrasp.analysis.media import VideoRecorder, trial_picture
from simgrasp.analysis.record import TrialRecord
from simgrasp.bench.protocol import DEFAULT_PROTOCOL, Protocol, get_protocol
from simgrasp.camera_model import CameraFrame, CameraIntrinsics
from simgrasp.control.arm_scene import ArmScene
from simgrasp.control.execution import ExecutionConfig, execute_grasp
from simgrasp.grasp.lifting import (
    MAX_APPROACH_TILT_DEG,
    DepthSurface,
    GraspPointConfig,
    pose_rectangles,
    robot_grasp,
    robot_grasp_from_pose,
)
from simgrasp.grasp.outcome import Failure
from simgrasp.grasp.pose import GraspPose, GraspPoses
from simgrasp.grasp.rectangle import (
    Detections,
    GraspRectangle,
    rectangle_corners,
    rectangle_metric,
)
from simgrasp.grasp.selection import select_grasp
from simgrasp.grasp.table_plane import PlaneFitConfig, TablePlane, estimate_table_plane
from simgrasp.groundtruth.candidate_cache import cached_object_grasp_candidates, default_cache_dir
from simgrasp.groundtruth.grasp_labels import (
    LabelConfig,
    ObjectGraspCandidates,
    chord_rectangles,
    ground_truth_rectangles,
)
from simgrasp.objects.asset import ObjectAsset
from simgrasp.objects.materials import get_material
from simgrasp.objects.resting_poses import (
    RestingPose,
    closest_resting_pose,
    other_resting_pose,
    posed_mesh_file,
)
from simgrasp.phase_timer import PhaseTimer
from simgrasp.policies.base import Policy, PrivilegedView, View, is_privileged
from simgrasp.policies.isolation import PolicyFault
from simgrasp.sim.calibration import Calibration
from simgrasp.sim.clutter import ClutterConfig
from simgrasp.sim.depth_sensor import sense
from simgrasp.sim.perturbation import LightsAndCamera, Perturbation, PerturbationConfig
from simgrasp.sim.robot import HEAD_CAMERA, SIDE_CAMERA
from simgrasp.sim.world import World, WorldConfig


def trial_seed(run_seed: int, object_name: str, trial: int) -> int:
    """The seed of trial ``trial`` of ``object_name`` in a run seeded ``run_seed``."""
    sequence = np.random.SeedSequence([int(run_seed), zlib.crc32(object_name.encode()), int(trial)])
    return int(sequence.generate_state(1, dtype=np.uint32)[0])


@dataclass(frozen=True)
class TrialConfig:
    """Everything a trial needs besides the object, the policy and the seed.

    ``protocol`` fixes sensing and selection (:mod:`simgrasp.bench.protocol`). The grasp
    vector (the mean surface normal) is first turned so that the jaw axis is level (both
    fingertips at one height: a thin object on the table is reached by both), then toward
    straight down until it is at most ``max_approach_tilt_deg`` from it, as a robot's planner
    clips it to a cone it executes reliably. ``table_fit`` is the RANSAC fit of the table
    plane the fingertips keep clear of, when the protocol estimates it from depth;
    ``perturbations`` move the head camera (after calibration) and the lights per trial.
    """

    protocol: Protocol = field(default_factory=lambda: get_protocol(DEFAULT_PROTOCOL))
    max_approach_tilt_deg: float = MAX_APPROACH_TILT_DEG
    table_fit: PlaneFitConfig = field(default_factory=PlaneFitConfig)
    perturbations: PerturbationConfig = field(default_factory=PerturbationConfig)
    clutter: ClutterConfig | None = None
    world: WorldConfig = field(default_factory=WorldConfig)
    labels: LabelConfig = field(default_factory=LabelConfig)
    grasp_point: GraspPointConfig = field(default_factory=GraspPointConfig)
    execution: ExecutionConfig = field(default_factory=ExecutionConfig)

    @property
    def depth_sensor(self) -> str:
        """The depth model the trial's view is sensed with."""
        return self.protocol.depth_sensor


def object_labels(asset: ObjectAsset, labels: LabelConfig) -> LabelConfig:
    """``labels`` with the antipodal friction cone no wider than the object's material allows
    (the low end of its friction range), so a glass's labels assume glass."""
    return replace(labels, friction_coef=min(labels.friction_coef, asset.friction_range[0]))


class ObjectSession(ArmScene):
    """An object's (or a clutter scene's objects') :class:`~simgrasp.control.arm_scene.ArmScene`
    and the ground-truth grasp candidates of each object, reused across its trials.

    With ``media_dir``, each attempt also saves its picture (``<stem>.png``, whatever its
    outcome) and, when the arm moved, a side-camera video (``<stem>.mp4``); a trial's stem
    is ``<object>_<trial>``. Ground truth computed for a mesh (once: then cached) is
    announced on standard error.
    """

    def __init__(
        self,
        assets: ObjectAsset | Sequence[ObjectAsset],
        config: TrialConfig,
        media_dir: Path | None = None,
    ) -> None:
        super().__init__(assets, config.world)
        self.media_dir = media_dir
        self.lights_and_camera = LightsAndCamera(self.world.model, HEAD_CAMERA)
        self.video = VideoRecorder(self.world.model, SIDE_CAMERA) if media_dir else None
        self._labels = config.labels
        self._natural = {a.name: self._object_candidates(a, a.visual_mesh) for a in self.assets}
        #: Each object's candidates, in the world's order, in its rest frame.
        self.candidates: list[ObjectGraspCandidates] = [self._natural[a.name] for a in self.assets]
        #: Each object's rest frame (:mod:`~simgrasp.objects.resting_poses`): identity
        #: while it rests in its natural pose.
        self.T_rest_object: list[np.ndarray] = [np.eye(4) for _ in self.assets]
        self._posed: dict[tuple[str, str], ObjectGraspCandidates] = {}
        #: Where posed meshes go when the cache is off (made on first use).
        self._scratch_dir: tempfile.TemporaryDirectory[str] | None = None

    def _object_candidates(self, asset: ObjectAsset, mesh: Path) -> ObjectGraspCandidates:
        return cached_object_grasp_candidates(
            mesh,
            zlib.crc32(asset.name.encode()),
            object_labels(asset, self._labels),
            default_cache_dir(),
            announce=lambda line: print(f"simgrasp: {line}", file=sys.stderr, flush=True),
        )

    def rest_in(self, index: int, resting: RestingPose | None) -> None:
        """Object ``index`` rests in the stable pose ``resting`` (None: its natural pose):
        its ground-truth candidates are those of its mesh in that pose's rest frame
        (computed on first use, cached like the natural ones)."""
        asset = self.assets[index]
        if resting is None:
            self.candidates[index], self.T_rest_object[index] = self._natural[asset.name], np.eye(4)
            return
        key = (asset.name, resting.key())
        if key not in self._posed:
            folder = default_cache_dir()
            folder = (folder / "posed_meshes") if folder is not None else self._scratch()
            posed = posed_mesh_file(asset.visual_mesh, resting, folder)
            self._posed[key] = self._object_candidates(asset, posed)
        self.candidates[index], self.T_rest_object[index] = self._posed[key], resting.T_rest_object

    def rest_as_settled(self, index: int) -> None:
        """:meth:`rest_in` the stable pose nearest to object ``index``'s orientation now
        (in a clutter scene an object tips over, or leans on another: its ground truth is
        then that of the nearest stable pose, exact where it rests in one)."""
        self.world.focus(index)
        R = self.world.T_world_object()[:3, :3]
        self.rest_in(index, closest_resting_pose(self.assets[index].visual_mesh, R))

    def _scratch(self) -> Path:
        if self._scratch_dir is None:
            self._scratch_dir = tempfile.TemporaryDirectory(prefix="simgrasp-posed-")
        return Path(self._scratch_dir.name)

    def media_path(self, stem: str, suffix: str) -> Path:
        assert self.media_dir is not None
        self.media_dir.mkdir(parents=True, exist_ok=True)
        return self.media_dir / f"{stem}{suffix}"

    def close(self) -> None:
        super().close()
        if self.video is not None:
            self.video.close()
        if self._scratch_dir is not None:
            self._scratch_dir.cleanup()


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
        "protocol": config.protocol.name,
        "depth_sensor": config.depth_sensor,
        "calibration_residual_mm": round(1000 * calibration.residual_m, 4),
        "calibration_error_mm": round(1000 * calibration.error_m, 4),
        "calibration_draw": calibration.draw,
        "collision": None if asset.collision is None else asset.collision.as_dict(),
    }


@dataclass(frozen=True)
class AttemptStreams:
    """The random streams of one grasp attempt: the depth sensor's noise, the policy's, the
    table-plane fit's and the oracle's chord rectangles'."""

    sensor: np.random.Generator
    policy: np.random.Generator
    table: np.random.Generator
    chord: np.random.Generator


@dataclass(frozen=True)
class Attempt:
    """What a grasp attempt is given besides the session.

    Attributes:
        policy_name, policy: the policy under test.
        calibration: the run's estimated camera calibration.
        config: the trial configuration.
        frictions: each object's drawn sliding friction, in the world's order.
        on_table: the objects still in the scene (ground truth, chords, targets).
        media_stem: the file stem of the attempt's media.
    """

    policy_name: str
    policy: Policy
    calibration: Calibration
    config: TrialConfig
    frictions: Sequence[float]
    on_table: Sequence[int]
    media_stem: str


def run_trial(
    session: ObjectSession,
    trial: int,
    seed: int,
    policy_name: str,
    policy: Policy,
    calibration: Calibration,
    config: TrialConfig,
) -> TrialRecord:
    """Run one single-object trial and return its record."""
    asset, world = session.asset, session.world
    spawn_rng, sensor_rng, policy_rng, material_rng, table_rng, perturb_rng, chord_rng = (
        np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(7)
    )
    row: dict[str, Any] = trial_header(asset, trial, seed, policy_name, config, calibration)
    timer = PhaseTimer()

    perturbation = Perturbation()
    if config.perturbations.active:
        perturbation = config.perturbations.draw(perturb_rng)
        row["perturbation"] = perturbation.as_dict()
    perturbation.apply(session.lights_and_camera)
    world.reset()
    friction = get_material(asset.material).draw_friction(material_rng)
    world.set_object_friction(friction)
    row["object_friction"] = round(friction, 6)
    resting = None
    if perturbation.resting_pose_quantile:
        resting = other_resting_pose(asset.visual_mesh, perturbation.resting_pose_quantile[0])
        if resting is not None:  # the object-frame axis that points up
            row["perturbation"]["resting_pose_up"] = _rounded(resting.T_rest_object[2, :3])
    session.rest_in(0, resting)
    position, quat = world.spawn_object(spawn_rng, resting)
    row["object_pose"] = {"position_m": _rounded(position), "quat_wxyz": _rounded(quat)}
    timer.lap("settle")
    attempt = Attempt(
        policy_name, policy, calibration, config, [friction], [0], f"{asset.name}_{trial:03d}"
    )
    streams = AttemptStreams(sensor_rng, policy_rng, table_rng, chord_rng)
    return grasp_attempt(session, attempt, streams, row, timer)


def grasp_attempt(
    session: ObjectSession,
    attempt: Attempt,
    streams: AttemptStreams,
    row: dict[str, Any],
    timer: PhaseTimer,
) -> TrialRecord:
    """From the settled scene to the attempt's record: render and sense, the policy, the
    paper's selection, lifting through the estimated calibration, execution and judgement
    (on the rectangle's target object). ``row`` holds the header fields; the target's
    ``object``, ``category`` and ``split`` are filled in when the scene has several objects."""
    world, config, calibration = session.world, attempt.config, attempt.calibration

    shown = _Shown()

    def finish(failure: Failure | None, **outcome: Any) -> TrialRecord:
        if session.media_dir is not None:
            row["media"] = f"{session.media_dir.name}/{attempt.media_stem}"
            _save_picture(session, attempt.media_stem, shown, failure, row.get("score"))
        return TrialRecord(**row, **outcome, failure=failure, timings=_with_total(timer.rounded()))

    frame = session.camera.capture(world.data)
    shown.rgb = frame.rgb
    depth_m = sense(frame, world, config.depth_sensor, streams.sensor)
    shown.depth_m = depth_m
    gt_rects, gt_scores = view_ground_truth(session, frame, attempt.on_table, config.labels)
    row["n_ground_truth"] = int(len(gt_rects))
    table = believed_table(depth_m, frame.intrinsics, calibration, world, config, streams.table)
    timer.lap("render")

    view = View(frame.rgb, depth_m, frame.intrinsics, calibration.T_robot_camera.copy())
    if is_privileged(attempt.policy):
        row["privileged"] = True
        verify = grasp_verifier(session, frame, depth_m, table, attempt)

        def chords() -> np.ndarray:
            return silhouette_chords(frame, world, attempt.on_table, config.labels, streams.chord)

        view = PrivilegedView(
            view.rgb, view.depth_m, view.intrinsics, view.T_robot_camera,
            gt_rects, gt_scores, verify, chords,
        )  # fmt: skip
    try:
        output = attempt.policy(view, streams.policy)
    except PolicyFault as fault:  # an isolated policy: raised, timed out or crashed
        return finish(fault.failure, error=fault.detail, policy_exit_status=fault.exit_status)
    except Exception as error:  # noqa: BLE001 - the policy's fault, recorded in its row
        return finish(Failure.POLICY_ERROR, error=f"{type(error).__name__}: {error}")
    timer.lap("policy")
    candidates = policy_candidates(output, frame.intrinsics, config.labels.plate_m)
    if isinstance(candidates, str):
        return finish(Failure.POLICY_ERROR, error=candidates)
    rects, scores = candidates
    shown.rects, shown.scores = rects, scores
    if len(rects) == 0:
        return finish(Failure.NO_CANDIDATE)

    chosen = select_grasp(rects, scores, top1_fallback=config.protocol.top1_fallback)
    if chosen is None:  # none scored above 0.5: the paper executes nothing
        row["score"] = round(float(scores.max()), 6)
        return finish(Failure.NO_CANDIDATE)
    shown.chosen = chosen
    rect = rects[chosen]
    row["grasp"] = GraspRectangle.from_array(rect).as_dict()
    row["score"] = round(float(scores[chosen]), 6)
    row["detection_ok"] = bool(rectangle_metric(rect, gt_rects)) if len(gt_rects) else None

    if isinstance(output, GraspPoses):
        row["grasp_kind"] = "pose"
        grasp_robot = robot_grasp_from_pose(
            output.pose(chosen), calibration.T_robot_camera, config.max_approach_tilt_deg
        )
    else:
        surface = DepthSurface.of(depth_m, frame.intrinsics, config.grasp_point)
        grasp_robot = lifted_grasp(rect, surface, calibration, config, table)
    if isinstance(grasp_robot, Failure):
        return finish(grasp_robot)
    row["grasp_pose_robot"] = grasp_robot.as_dict()
    target = target_object(rect, frame, world, attempt.on_table, grasp_robot.position_m)
    world.focus(target)
    if len(world.objects) > 1:
        asset = world.objects[target].asset
        row.update(object=asset.name, category=asset.category, split=asset.split)
        row["object_friction"] = round(float(attempt.frictions[target]), 6)
    timer.lap("grasp_point")

    if table is None:  # the depth shows no table plane to keep the fingertips clear of
        return finish(Failure.NO_DEPTH)
    table_height_m = table.height_below_m(grasp_robot.position_m)
    row["table_height_m"] = round(table_height_m, 6)

    # execute_grasp turns a simulator error into ``physics_error``; anything else escapes to
    # the runner's one error boundary (``trial_error``).
    result = execute_grasp(
        world, grasp_robot, table_height_m, config.execution, recorder=session.video
    )
    if session.video is not None:
        session.video.save(session.media_path(attempt.media_stem, ".mp4"))
    execution = result.as_dict()
    execution.pop("success")
    execution.pop("failure")
    for phase, seconds in execution.pop("phase_timings_s").items():
        timer.seconds[f"execute_{phase}"] = seconds
    return finish(result.failure, success=result.success, execution=execution)


def view_ground_truth(
    session: ObjectSession, frame: CameraFrame, on_table: Sequence[int], labels: LabelConfig
) -> tuple[np.ndarray, np.ndarray]:
    """The view's ground-truth rectangles ``(M, 5)`` and scores ``(M,)``: those of every
    object in ``on_table``, in that order, each from its mesh in its true pose."""
    world = session.world
    rects, scores = [], []
    for index in on_table:
        world.focus(index)
        T_world_rest = world.T_world_object() @ np.linalg.inv(session.T_rest_object[index])
        r, s = ground_truth_rectangles(
            session.candidates[index], T_world_rest, world.table_height_m, frame, labels
        )
        rects.append(r)
        scores.append(s)
    world.focus(on_table[0] if on_table else 0)
    if not rects:
        return np.zeros((0, 5)), np.zeros(0)
    return np.concatenate(rects), np.concatenate(scores)


def target_object(
    rect: np.ndarray,
    frame: CameraFrame,
    world: World,
    on_table: Sequence[int],
    grasp_position_m: np.ndarray,
) -> int:
    """The object a rectangle ``(5,)`` [px, deg] aims at: of ``on_table``, the one whose
    geoms the renderer shows at the most pixels inside it; where it shows none, the one
    whose frame lies nearest (horizontally) to the grasp point (robot frame [m])."""
    if len(on_table) == 1:
        return int(on_table[0])
    mask = np.zeros(frame.geom_ids.shape, np.uint8)
    corners = rectangle_corners(np.asarray(rect)[None])[0]
    cv2.fillPoly(mask, [np.round(corners).astype(np.int32)], 1)
    seen = frame.geom_ids[mask.astype(bool)]
    counts = [int(np.isin(seen, list(world.objects[i].geom_ids)).sum()) for i in on_table]
    if max(counts) > 0:
        return int(on_table[int(np.argmax(counts))])
    positions = np.array([world.data.qpos[world.objects[i].qpos][:2] for i in on_table])
    distances = np.linalg.norm(positions - np.asarray(grasp_position_m)[:2], axis=1)
    return int(on_table[int(np.argmin(distances))])


#: Chord rectangles drawn across the object's silhouette per view (for the oracle).
CHORD_RECTANGLES = 24


def silhouette_chords(
    frame: CameraFrame,
    world: World,
    on_table: Sequence[int],
    labels: LabelConfig,
    rng: np.random.Generator,
) -> np.ndarray:
    """``(K, 5)`` chord rectangles across the true silhouette of the objects ``on_table`` in
    ``frame`` (the renderer's geom ids), one finger plate tall at their median depth."""
    geoms = frozenset().union(*(world.objects[i].geom_ids for i in on_table))
    mask = np.isin(frame.geom_ids, list(geoms))
    if not mask.any():
        return np.zeros((0, 5))
    depth_m = float(np.nanmedian(frame.depth_m[mask]))
    plate_px = labels.plate_m / frame.intrinsics.metres_per_pixel(depth_m)
    return chord_rectangles(mask, rng, CHORD_RECTANGLES, plate_px)


def grasp_verifier(
    session: ObjectSession,
    frame: CameraFrame,
    depth_m: np.ndarray,
    table: TablePlane | None,
    attempt: Attempt,
) -> Callable[[np.ndarray], bool]:
    """The view's privileged ``verify`` (the oracle's): whether the grasp this attempt would
    execute for a rectangle (its lifting, calibration, table clearance, target object) succeeds
    when the arm executes it in the session's world as it is now; the simulation is then
    rewound (:meth:`~simgrasp.sim.world.World.snapshot`), so the attempt's own execution of a
    verified rectangle starts from the same state and, MuJoCo being deterministic, succeeds
    too. Neighbours in a clutter scene are there, as they are for the attempt."""
    world, config = session.world, attempt.config
    surface = DepthSurface.of(depth_m, frame.intrinsics, config.grasp_point)  # once a view

    def verify(rect: np.ndarray) -> bool:
        grasp = lifted_grasp(rect, surface, attempt.calibration, config, table)
        if isinstance(grasp, Failure) or table is None:
            return False
        target = target_object(rect, frame, world, attempt.on_table, grasp.position_m)
        before = world.snapshot()
        try:
            world.focus(target)
            table_m = table.height_below_m(grasp.position_m)
            return execute_grasp(world, grasp, table_m, config.execution).success
        finally:
            world.restore(before)

    return verify


def believed_table(
    depth_m: np.ndarray,
    intrinsics: CameraIntrinsics,
    calibration: Calibration,
    world: World,
    config: TrialConfig,
    rng: np.random.Generator,
) -> TablePlane | None:
    """The table top the robot keeps its fingertips clear of: the plane estimated from the
    sensed depth through the estimated calibration (protocols with ``table_from_depth``), or
    the simulator's; None when the depth shows no table."""
    if not config.protocol.table_from_depth:
        return TablePlane(np.array([0.0, 0.0, 1.0]), world.table_height_m)
    return estimate_table_plane(
        depth_m, intrinsics, calibration.T_robot_camera, rng, config.table_fit
    )


def lifted_grasp(
    rect: np.ndarray,
    surface: DepthSurface,
    calibration: Calibration,
    config: TrialConfig,
    table: TablePlane | None,
) -> GraspPose | Failure:
    """:func:`~simgrasp.grasp.lifting.robot_grasp` on the view's depth ``surface`` (made with
    ``config.grasp_point``), through the *estimated* calibration, in the trial's cone, a
    rectangle on a depth hole read against the ``table`` the robot believes in."""
    return robot_grasp(
        rect, surface, calibration.T_robot_camera, config.max_approach_tilt_deg, table
    )


def policy_candidates(
    output: object, intrinsics: CameraIntrinsics, plate_m: float
) -> tuple[np.ndarray, np.ndarray] | str:
    """The image rectangles ``(N, 5)`` and scores ``(N,)`` the paper's selection chooses
    among: a policy's :class:`~simgrasp.grasp.rectangle.Detections` as they are, its
    :class:`~simgrasp.grasp.pose.GraspPoses` through their image rectangles
    (:func:`~simgrasp.grasp.lifting.pose_rectangles`, one finger plate ``plate_m`` tall);
    or why the output cannot be used (the row's ``policy_error``)."""
    if isinstance(output, GraspPoses):
        if not output.is_finite():
            return "the policy returned a grasp pose or score that is not finite"
        if len(output) == 0:
            return np.zeros((0, 5)), np.zeros(0)
        if np.any(output.position_m[:, 2] <= 0):
            return "the policy returned a grasp pose behind the camera (z <= 0)"
        rects = pose_rectangles(
            output.position_m, output.jaw_axis, output.opening_m, intrinsics, plate_m
        )
        return rects, output.scores
    if isinstance(output, Detections):
        if not (np.all(np.isfinite(output.rects)) and np.all(np.isfinite(output.scores))):
            return "the policy returned a rectangle or score that is not finite"
        return output.rects, output.scores
    return (
        f"the policy returned {type(output).__name__}; a policy returns Detections "
        "(image rectangles) or GraspPoses (6-DoF grasps in the camera frame)"
    )


@dataclass
class _Shown:
    """What a trial's picture shows, filled in as the attempt gets that far: the view
    ``rgb (H, W, 3)`` and sensed ``depth_m (H, W)`` [m], the policy's rectangles ``(N, 5)``
    [px, deg] and scores ``(N,)``, the chosen rectangle's index."""

    rgb: np.ndarray | None = None
    depth_m: np.ndarray | None = None
    rects: np.ndarray = field(default_factory=lambda: np.zeros((0, 5)))
    scores: np.ndarray = field(default_factory=lambda: np.zeros(0))
    chosen: int | None = None


def _save_picture(
    session: ObjectSession,
    stem: str,
    shown: _Shown,
    failure: Failure | None,
    score: float | None,
) -> None:
    """The attempt's picture (:func:`~simgrasp.analysis.media.trial_picture`) as
    ``<stem>.png``, with its outcome, whatever it is; nothing before the view was rendered."""
    if shown.rgb is None:
        return
    outcome = "success" if failure is None else f"failed: {failure.value}"
    detail = "" if score is None else f", score {score:.2f}"
    caption = f"{stem}: {outcome}{detail}"
    picture = trial_picture(
        shown.rgb, shown.depth_m, shown.rects, shown.scores, shown.chosen, caption
    )
    imageio.imwrite(session.media_path(stem, ".png"), picture)


def _with_total(timings: dict[str, float]) -> dict[str, float]:
    return {**timings, "total": round(sum(timings.values()), 6)}
