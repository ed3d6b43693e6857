"""The ``clutter`` protocol: grasp from a pile or a packed scene until the table is clear.

As in VGN's clutter experiments (Breyer et al. 2020): a scene of 3 to 6 objects
(:mod:`simgrasp.sim.clutter`) is grasped at again and again, one :func:`grasp attempt
<simgrasp.bench.trial.grasp_attempt>` each time, through the same sensing, selection,
lifting, calibration, IK and judgement as a single-object trial. A successful grasp removes
its object (it is parked off the table); after every attempt the arm goes back out of the
camera's view and the scene settles, and objects that left the table are removed too. The
scene ends when the table is clear or after ``max_consecutive_failures`` failed attempts in
a row (an attempt with no candidate above 0.5 counts as failed).

Each attempt is one row of ``trials.jsonl`` (its ``scene`` field says where it stands); a
scene's rows are written together when it ends, so a run stopped midway keeps every scene it
finished and ``--resume`` runs the others again from their start. The summary reports the
success rate of the attempts and the percent of objects cleared, per scene and overall
(:func:`simgrasp.analysis.report.summarize_clutter`).
"""

from __future__ import annotations

import sys
import time
import traceback
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from simgrasp.analysis.record import TrialRecord
from simgrasp.bench.ray_backend import RayBackend, run_on_ray
from simgrasp.bench.run_folder import FolderMode, RunFolder, run_inputs
from simgrasp.bench.run_limits import check_seed, check_trials
from simgrasp.bench.runner import RunOrigin, protocol_calibration, run_into_folder
from simgrasp.bench.trial import (
    Attempt,
    AttemptStreams,
    ObjectSession,
    TrialConfig,
    grasp_attempt,
    trial_header,
)
from simgrasp.bench.workers import run_in_workers
from simgrasp.errors import UserError
from simgrasp.grasp.outcome import Failure
from simgrasp.objects.asset import ObjectAsset
from simgrasp.objects.materials import get_material
from simgrasp.phase_timer import PhaseTimer
from simgrasp.policies.base import Policy
from simgrasp.sim.calibration import Calibration
from simgrasp.sim.clutter import ClutterConfig, park_object, place_objects, remove_departed

#: Mixed into the run seed to draw each scene's objects (its own stream).
SCENE_STREAM = 0xC1A7


@dataclass(frozen=True)
class SceneSpec:
    """One clutter scene of a run: its index, its own seed and its objects (in order)."""

    arrangement: str
    index: int
    seed: int
    assets: tuple[ObjectAsset, ...]

    @property
    def id(self) -> str:
        """``pile-003``: what names the scene in rows and messages."""
        return f"{self.arrangement}-{self.index:03d}"


def scene_list(
    objects: Sequence[ObjectAsset], scenes: int, run_seed: int, config: ClutterConfig
) -> list[SceneSpec]:
    """``scenes`` scenes, each of ``min_objects``..``max_objects`` objects drawn from
    ``objects`` (without repeats where there are enough), each from its own seed; a
    :class:`~simgrasp.errors.UserError` for counts or seeds outside :mod:`.run_limits`."""
    check_trials(scenes, "scenes")
    check_seed(run_seed, "seed")
    specs = []
    for index in range(scenes):
        sequence = np.random.SeedSequence([SCENE_STREAM, int(run_seed), index])
        rng = np.random.default_rng(sequence)
        count = int(rng.integers(config.min_objects, config.max_objects + 1))
        chosen = rng.choice(len(objects), size=count, replace=count > len(objects))
        seed = int(sequence.generate_state(1, dtype=np.uint32)[0])
        specs.append(SceneSpec(config.arrangement, index, seed, tuple(objects[i] for i in chosen)))
    return specs


@dataclass(frozen=True)
class SceneResult:
    """A scene's attempt rows, or why it was skipped (``skipped``, with no rows)."""

    spec: SceneSpec
    rows: list[TrialRecord]
    skipped: str | None = None

    @property
    def cleared(self) -> int:
        return sum(r.success for r in self.rows)


def run_scene(
    spec: SceneSpec,
    policy_name: str,
    policy: Policy,
    calibration: Calibration,
    config: TrialConfig,
    media_dir: Path | None = None,
) -> SceneResult:
    """Place the scene and grasp until it is clear or the failures in a row run out."""
    clutter = config.clutter or ClutterConfig()
    session = ObjectSession(spec.assets, config, media_dir)
    try:
        return _grasp_until_clear(session, spec, clutter, policy_name, policy, calibration, config)
    finally:
        session.close()


def failures_after(failures_in_row: int, success: bool) -> int:
    """The failed attempts in a row after one more attempt: a success starts the count
    again."""
    return 0 if success else failures_in_row + 1


def scene_ending(objects_on_table: int, failures_in_row: int, max_failures: int) -> str | None:
    """Why a clutter scene ends after an attempt, or None while it goes on: ``cleared`` when
    no object is left on the table, ``failures`` after ``max_failures`` failed attempts in a
    row (the clutter protocol's two-failures rule, ``ClutterConfig.max_consecutive_failures``)."""
    if objects_on_table == 0:
        return "cleared"
    if failures_in_row >= max_failures:
        return "failures"
    return None


def _grasp_until_clear(
    session: ObjectSession,
    spec: SceneSpec,
    clutter: ClutterConfig,
    policy_name: str,
    policy: Policy,
    calibration: Calibration,
    config: TrialConfig,
) -> SceneResult:
    world = session.world
    placement_rng, material_rng, perturb_rng = (
        np.random.default_rng(s) for s in np.random.SeedSequence(spec.seed).spawn(3)
    )
    world.reset()
    frictions = [get_material(a.material).draw_friction(material_rng) for a in spec.assets]
    for index, friction in enumerate(frictions):
        world.focus(index)
        world.set_object_friction(friction)
    perturbation = config.perturbations.draw(perturb_rng) if config.perturbations.active else None
    if perturbation is not None:
        perturbation.apply(session.lights_and_camera)
    on_table = place_objects(world, clutter, placement_rng)
    if len(on_table) < clutter.min_objects:
        return SceneResult(
            spec,
            [],
            f"only {len(on_table)} of {len(spec.assets)} objects "
            f"came to rest in the workspace (at least {clutter.min_objects})",
        )

    names = [a.name for a in spec.assets]
    rows: list[TrialRecord] = []
    failures_in_row = 0
    attempt_index = 0
    while scene_ending(len(on_table), failures_in_row, clutter.max_consecutive_failures) is None:
        streams = AttemptStreams(
            *(
                np.random.default_rng(s)
                for s in np.random.SeedSequence([spec.seed, attempt_index]).spawn(4)
            )
        )
        row = _attempt_header(spec, policy_name, config, calibration)
        if perturbation is not None:
            row["perturbation"] = perturbation.as_dict()
        scene: dict[str, Any] = {
            "id": spec.id,
            "arrangement": spec.arrangement,
            "attempt": attempt_index,
            "objects": names,
            "on_table": [names[i] for i in on_table],
        }
        for index in on_table:  # ground truth in the stable pose each rests nearest to
            session.rest_as_settled(index)
        attempt = Attempt(
            policy_name,
            policy,
            calibration,
            config,
            frictions,
            list(on_table),
            f"{spec.id}_{attempt_index:02d}",
        )
        timer = PhaseTimer()
        try:
            record = grasp_attempt(session, attempt, streams, row, timer)
        except Exception as error:  # noqa: BLE001 - recorded; the scene ends there
            record = TrialRecord(
                **row, failure=Failure.TRIAL_ERROR, error=f"{type(error).__name__}: {error}"
            )
            rows.append(
                replace(record, scene={**scene, "removed": None, "departed": [], "ended": "error"})
            )
            return SceneResult(spec, rows)
        removed = None
        if record.success:
            removed = world.focused
            park_object(world, removed)
        failures_in_row = failures_after(failures_in_row, record.success)
        world.reset_arm_to_clear()
        world.settle()
        before = [i for i in on_table if i != removed]
        on_table = remove_departed(world, before, clutter.workspace_margin_m)
        ended = scene_ending(len(on_table), failures_in_row, clutter.max_consecutive_failures)
        scene.update(
            removed=None if removed is None else names[removed],
            departed=[names[i] for i in before if i not in on_table],
            ended=ended,
        )
        rows.append(replace(record, scene=scene))
        attempt_index += 1
    return SceneResult(spec, rows)


def _attempt_header(
    spec: SceneSpec, policy_name: str, config: TrialConfig, calibration: Calibration
) -> dict[str, Any]:
    """An attempt row's header before its target is known: ``object`` and ``category`` are
    ``none`` (the attempt fills in its target's), ``split`` the scene's first object's."""
    header = trial_header(spec.assets[0], spec.index, spec.seed, policy_name, config, calibration)
    header.update(object="none", category="none")
    return header


def _scene_task(
    spec: SceneSpec,
    policy_name: str,
    calibration: Calibration,
    config: TrialConfig,
    run_dir: Path,
    save_media: bool,
    policy: Policy,
) -> SceneResult:
    """One scene, its failure to build recorded as its row (a worker task, too)."""
    media = run_dir / "media" if save_media else None
    try:
        return run_scene(spec, policy_name, policy, calibration, config, media)
    except Exception as error:  # noqa: BLE001 - the scene's one row records it
        return _error_result(spec, policy_name, config, calibration, error, run_dir)


def _scene_chunk(
    specs: Sequence[SceneSpec],
    policy_name: str,
    calibration: Calibration,
    config: TrialConfig,
    run_dir: Path,
    policy: Policy,
) -> list[SceneResult]:
    """A Ray actor's task: each scene of ``specs`` with the actor's ``policy`` (media are
    written on the driver's machine only, so none)."""
    return [_scene_task(s, policy_name, calibration, config, run_dir, False, policy) for s in specs]


def _error_result(
    spec: SceneSpec,
    policy_name: str,
    config: TrialConfig,
    calibration: Calibration,
    error: Exception,
    run_dir: Path,
) -> SceneResult:
    """A scene whose world could not be built or placed: one ``object_error`` row (its
    traceback in ``errors.log``)."""
    with (run_dir / "errors.log").open("a") as log:
        log.write(f"{spec.id}:\n{traceback.format_exc()}\n")
    names = [a.name for a in spec.assets]
    scene = {
        "id": spec.id,
        "arrangement": spec.arrangement,
        "attempt": 0,
        "objects": names,
        "on_table": [],
        "removed": None,
        "departed": [],
        "ended": "error",
    }
    row = _attempt_header(spec, policy_name, config, calibration)
    record = TrialRecord(
        **row, failure=Failure.OBJECT_ERROR, error=f"{type(error).__name__}: {error}", scene=scene
    )
    return SceneResult(spec, [record])


SceneProgressFn = Callable[[SceneResult, int, int, float], None]


def print_scene_progress(result: SceneResult, done: int, total: int, elapsed_s: float) -> None:
    """One line per finished scene on the standard error."""
    if result.skipped is not None:
        line = f"skipped: {result.skipped}"
    else:
        last = result.rows[-1].scene if result.rows else None
        ended = last["ended"] if last else "?"
        line = (
            f"{len(result.spec.assets)} objects, {len(result.rows)} attempts, "
            f"{result.cleared} cleared ({ended})"
        )
    print(
        f"[{done:>3}/{total}] {result.spec.id}: {line}  ({elapsed_s:6.1f} s)",
        file=sys.stderr,
        flush=True,
    )


def run_clutter_benchmark(
    specs: Sequence[SceneSpec],
    policy_name: str,
    policy: Policy,
    run_dir: Path,
    config: TrialConfig,
    progress: SceneProgressFn | None = None,
    mode: FolderMode = FolderMode.NEW,
    calibration: Calibration | None = None,
    save_media: bool = False,
    origin: RunOrigin = RunOrigin(),
    workers: int | None = 1,
    policy_spec: str | None = None,
    backend: RayBackend | None = None,
) -> dict:
    """Run the clutter scenes ``specs`` into the run folder ``run_dir``; return the summary.

    The run folder behaves as :func:`~simgrasp.bench.runner.run_benchmark`'s (lock,
    ``run.json``, resume, signals, ``workers``: one scene per worker task, or per Ray actor
    task with a Ray ``backend``, the rows those of one process); a scene is skipped (a
    warning, no rows) when too few of its objects come to rest in the workspace.
    """
    if backend is not None and save_media:
        raise UserError("--save-media writes media on this machine: run it without --backend ray")
    if config.clutter is None:
        config = replace(config, clutter=ClutterConfig())
    trial_keys = [[s.id, s.seed, [a.name for a in s.assets]] for s in specs]
    assets = [a for s in specs for a in s.assets]
    inputs = run_inputs(assets, trial_keys, policy_name, origin.policy_source, config, origin.seed)
    calibration = calibration or protocol_calibration(config, origin.seed or 0)
    started = time.perf_counter()
    finished: list[str] = []

    def batches(folder: RunFolder) -> Iterator[list[TrialRecord]]:
        done_scenes = {r.scene["id"] for r in folder.rows if r.scene is not None}
        finished.extend(done_scenes)
        todo = [s for s in specs if s.id not in done_scenes]
        settings = (policy_name, calibration, config, folder.path, save_media)
        results: Iterator[SceneResult]
        if backend is not None:
            run_chunk = partial(
                _scene_chunk, policy_name=policy_name, calibration=calibration, config=config
            )
            chunks = run_on_ray(
                [[spec] for spec in todo], run_chunk, policy, policy_spec, backend, workers,
                folder.path / "errors.log",
            )  # fmt: skip
            results = (result for chunk in chunks for result in chunk)
        elif (workers or 1) > 1:
            tasks = [partial(_scene_task, spec, *settings) for spec in todo]
            results = run_in_workers(tasks, workers or 1, policy, policy_spec)
        else:
            results = (_scene_task(spec, *settings, policy) for spec in todo)
        for result in results:
            spec = result.spec
            finished.append(spec.id)
            if result.skipped is not None:
                print(f"warning: scene {spec.id} skipped: {result.skipped}", file=sys.stderr)
            if progress is not None:
                progress(result, len(finished), len(specs), time.perf_counter() - started)
            yield result.rows

    def done(folder: RunFolder) -> str:
        return f"{len(finished)} of {len(specs)} scenes"

    return run_into_folder(
        Path(run_dir), inputs, mode, calibration, origin, batches, done, policy, policy_spec
    )
