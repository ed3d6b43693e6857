"""Whole runs, as the CLI and the Python API both call them: one policy on a trial or scene
list, several policies on the identical trials (``compare``), and the regression gate
(``regress``).

This is the one place that tells a clutter protocol (scenes, :mod:`.clutter`) from a
single-object one (trials, :mod:`.runner`), and a run of one calibration draw (one run folder
of :mod:`.run_folder`) from a run of several (a run folder per draw inside the run's folder,
pooled by :mod:`simgrasp.analysis.draws`).
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from simgrasp.analysis.clutter_compare import (
    compare_clutter_runs,
    format_clutter_comparison,
    scene_outcomes,
)
from simgrasp.analysis.clutter_regression import SceneVerdict, judge_scenes
from simgrasp.analysis.compare import compare_runs, format_comparison
from simgrasp.analysis.draws import draw_folder, read_run, write_pooled_report
from simgrasp.analysis.plots import plot_comparison
from simgrasp.analysis.regression import (
    ALPHA,
    FLIP_RATE,
    Baseline,
    RegressionSpec,
    Verdict,
    judge,
    outcomes_of,
    read_baseline,
    write_baseline,
)
from simgrasp.bench.clutter import print_scene_progress, run_clutter_benchmark, scene_list
from simgrasp.bench.protocol import get_protocol
from simgrasp.bench.ray_backend import RayBackend
from simgrasp.bench.run_folder import FolderMode, file_sha256
from simgrasp.bench.runner import (
    RunOrigin,
    TrialSpec,
    print_progress,
    protocol_calibration,
    run_benchmark,
    trial_list,
)
from simgrasp.bench.trial import TrialConfig
from simgrasp.errors import UserError
from simgrasp.objects.asset import ObjectAsset
from simgrasp.objects.library import load_library
from simgrasp.output_paths import write_text_atomically
from simgrasp.policies.base import Policy
from simgrasp.sim.calibration import Calibration
from simgrasp.sim.clutter import ClutterConfig

#: What a comparison writes into its folder, beside one run folder per policy.
COMPARISON_FILES = ("compare.json", "compare.md", "compare.png")
#: Calibration draws of a run whose every draw gets at least 2 trials per object.
DEFAULT_CALIBRATIONS = 5


def default_calibrations(trials: int, config: TrialConfig) -> int:
    """The draws a run makes unless told: :data:`DEFAULT_CALIBRATIONS` under a protocol that
    estimates its calibration from sensed markers, when each draw then gets at least two
    trials per object (``trials >= 10``); one otherwise (a clutter run, an exact calibration,
    or too few trials to spread)."""
    protocol = config.protocol
    if protocol.clutter or not protocol.sensed_calibration:
        return 1
    return DEFAULT_CALIBRATIONS if trials >= 2 * DEFAULT_CALIBRATIONS else 1


@dataclass(frozen=True)
class Execution:
    """How a run executes, whatever it runs.

    Attributes:
        mode: what to do with rows already in the run folder.
        workers: processes (or, with ``backend``, Ray actors; None: one per cluster CPU).
        backend: a Ray backend, or None for this machine's processes.
        progress: show progress on standard error: a live line on a terminal, else a line
            per finished trial (scene).
        verbose: a line per finished trial even on a terminal.
        save_media: write each trial's view and a side-camera video under ``media/``.
    """

    mode: FolderMode = FolderMode.NEW
    workers: int | None = 1
    backend: RayBackend | None = None
    progress: bool = False
    verbose: bool = False
    save_media: bool = False


def run_policy(
    objects: Sequence[ObjectAsset],
    trials: int,
    config: TrialConfig,
    label: str,
    policy: Policy,
    run_dir: Path,
    execution: Execution = Execution(),
    origin: RunOrigin = RunOrigin(),
    policy_spec: str | None = None,
    calibration: Calibration | None = None,
    calibrations: int = 1,
) -> dict:
    """Run ``policy`` (named ``label``) on ``trials`` per object (scenes, under a clutter
    protocol) seeded by ``origin.seed`` into ``run_dir``, over ``calibrations`` calibration
    draws (trial ``t`` of each object in draw ``t mod calibrations``); return the run's
    summary (pooled over the draws, with ``calibration_draws``)."""
    seed = origin.seed or 0
    if calibrations > 1:
        return _run_draws(
            objects, trials, config, label, policy, run_dir, execution, origin, policy_spec,
            calibrations,
        )  # fmt: skip
    if config.protocol.clutter:
        clutter = config.clutter or ClutterConfig()
        return run_clutter_benchmark(
            scene_list(objects, trials, seed, clutter),
            label,
            policy,
            run_dir,
            replace(config, clutter=clutter),
            progress=print_scene_progress if execution.progress else None,
            mode=execution.mode,
            calibration=calibration,
            save_media=execution.save_media,
            origin=origin,
            workers=execution.workers,
            policy_spec=policy_spec,
            backend=execution.backend,
        )
    return _run_trials(
        trial_list(objects, trials, seed), label, policy, run_dir, config, execution, origin,
        policy_spec, calibration,
    )  # fmt: skip


def _run_trials(
    specs: Sequence[TrialSpec],
    label: str,
    policy: Policy,
    run_dir: Path,
    config: TrialConfig,
    execution: Execution,
    origin: RunOrigin,
    policy_spec: str | None,
    calibration: Calibration | None,
) -> dict:
    """:func:`~simgrasp.bench.runner.run_benchmark` of ``specs`` as ``execution`` says."""
    return run_benchmark(
        specs,
        label,
        policy,
        run_dir,
        config,
        progress=print_progress(live=False if execution.verbose else None)
        if execution.progress
        else None,
        mode=execution.mode,
        calibration=calibration,
        save_media=execution.save_media,
        origin=origin,
        workers=execution.workers,
        policy_spec=policy_spec,
        backend=execution.backend,
    )


def _run_draws(
    objects: Sequence[ObjectAsset],
    trials: int,
    config: TrialConfig,
    label: str,
    policy: Policy,
    run_dir: Path,
    execution: Execution,
    origin: RunOrigin,
    policy_spec: str | None,
    calibrations: int,
) -> dict:
    """:func:`run_policy` over several calibration draws, one run folder each."""
    if config.protocol.clutter:
        raise UserError(
            "clutter scenes share one calibration draw per run seed: give --calibrations 1 "
            "and vary --seed"
        )
    if trials < calibrations:
        raise UserError(
            f"--calibrations {calibrations} needs at least {calibrations} trials per object "
            f"(got --trials {trials}): each draw gets trial t of every object with t mod "
            f"{calibrations} its index"
        )
    seed = origin.seed or 0
    specs = trial_list(objects, trials, seed)
    for draw in range(calibrations):
        calibration = protocol_calibration(config, seed, draw)
        if execution.progress:
            print(
                f"calibration draw {draw + 1} of {calibrations}: workspace error "
                f"{1000 * calibration.error_m:.2f} mm -> {draw_folder(run_dir, draw)}",
                file=sys.stderr,
                flush=True,
            )
        draw_specs = [s for s in specs if s.trial % calibrations == draw]
        _run_trials(
            draw_specs, label, policy, draw_folder(run_dir, draw), config, execution, origin,
            policy_spec, calibration,
        )  # fmt: skip
    return write_pooled_report(run_dir)


def run_comparison(
    policies: Sequence[tuple[str, str, Policy]],
    objects: Sequence[ObjectAsset],
    trials: int,
    config: TrialConfig,
    out: Path,
    scope: str,
    execution: Execution = Execution(),
    origin: Callable[[str], RunOrigin] = lambda spec: RunOrigin(),
    announce: Callable[[str], None] = lambda line: None,
    calibrations: int = 1,
) -> dict:
    """Run each ``(label, spec, policy)`` on the identical trial list (objects, poses and
    calibration draws), or under a clutter protocol the identical scenes, into
    ``out/<label>``; write and return the comparison (``compare.json``, ``compare.md``; paired
    by trial, :mod:`simgrasp.analysis.compare`, or by scene,
    :mod:`simgrasp.analysis.clutter_compare`). ``origin(spec)`` gives each run's origin (its seed is
    the run seed); ``announce`` gets one line per policy as its run starts."""
    labels = [label for label, _, _ in policies]
    if len(policies) < 2:
        raise UserError("compare needs at least two policies or checkpoints")
    if len(set(labels)) != len(labels):
        raise UserError(f"policies must have distinct labels, got {', '.join(labels)}")
    for stale in COMPARISON_FILES:  # a comparison that fails midway leaves none behind
        (out / stale).unlink(missing_ok=True)
    seed = origin(policies[0][1]).seed or 0
    # One draw: computed once and shared; several: each run draws the same ones again.
    calibration = protocol_calibration(config, seed) if calibrations == 1 else None
    clutter = config.protocol.clutter
    size = f"{trials} scene{'s' * (trials != 1)}" if clutter else f"{len(objects) * trials} trials"
    runs = {}
    for label, spec, policy in policies:
        announce(f"{label} ({size}) -> {out / label}")
        run_policy(
            objects, trials, config, label, policy, out / label, execution, origin(spec), spec,
            calibration, calibrations,
        )  # fmt: skip
        runs[label] = read_run(out / label)
    try:
        comparison = compare_clutter_runs(runs, scope) if clutter else compare_runs(runs, scope)
    except ValueError as error:  # rows of an earlier run kept by --resume
        raise UserError(f"{error} (a folder under {out} holds another run's rows)") from None
    write_text_atomically(out / "compare.json", json.dumps(comparison, indent=2) + "\n")
    text = format_clutter_comparison(comparison) if clutter else format_comparison(comparison)
    write_text_atomically(out / "compare.md", text)
    if not clutter:
        plot_comparison(comparison, out / "compare.png")
    return comparison


def run_regression(
    label: str,
    policy_spec: str,
    policy: Policy,
    baseline_file: Path,
    run_dir: Path,
    update: RegressionSpec | None = None,
    execution: Execution = Execution(),
    origin: Callable[[int], RunOrigin] = lambda seed: RunOrigin(seed=seed),
    alpha: float = ALPHA,
    flip_rate: float = FLIP_RATE,
) -> Verdict | SceneVerdict | Baseline:
    """Run the trial list of the baseline at ``baseline_file`` with ``policy`` into
    ``run_dir`` and pair it with the baseline's outcomes (:func:`~simgrasp.analysis.
    regression.judge`; a clutter list scene by scene, :func:`~simgrasp.analysis.
    clutter_regression.judge_scenes`); with ``update`` (a trial list), run that list and
    write it with every outcome as the new baseline instead, and return it. ``origin(seed)``
    gives the run's origin for the list's seed. A clutter list without an arrangement is
    the default one's (pile); an arrangement outside the clutter protocol is a UserError."""
    baseline = None if update is not None else read_baseline(baseline_file)
    spec = update if update is not None else baseline.spec  # type: ignore[union-attr]
    protocol = get_protocol(spec.protocol)
    clutter = None
    if protocol.clutter:
        clutter = ClutterConfig(spec.arrangement) if spec.arrangement else ClutterConfig()
        spec = replace(spec, arrangement=clutter.arrangement)
    elif spec.arrangement is not None:
        raise UserError(f"--arrangement needs --protocol clutter (got {spec.protocol})")
    run_policy(
        load_library().select(spec.objects),
        spec.trials,
        TrialConfig(protocol=protocol, clutter=clutter),
        label,
        policy,
        run_dir,
        execution,
        origin(spec.seed),
        policy_spec,
        calibrations=spec.calibrations,
    )
    rows = read_run(run_dir)
    scenes = scene_outcomes(rows) if clutter is not None else {}
    outcomes = {} if clutter is not None else outcomes_of(rows)
    if baseline is None:
        source = origin(spec.seed).policy_source
        sha256 = file_sha256(source) if source else None
        written = Baseline(spec, outcomes, label, policy_spec, sha256, scenes)
        write_baseline(baseline_file, written)
        return written
    if clutter is not None:
        return judge_scenes(scenes, baseline.scenes, alpha)
    return judge(outcomes, baseline.outcomes, alpha, flip_rate)
