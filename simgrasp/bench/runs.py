"""Whole runs, as the CLI and the Python API both call them: one policy on a trial or scene
list, several policies on the identical trials (``compare``), and the regression gate
(``regress``).

This is the one place that tells a clutter protocol (scenes, :mod:`.clutter`) from a
single-object one (trials, :mod:`.runner`); what a run writes is the run folder of
:mod:`.run_folder` in both cases.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from simgrasp.analysis.compare import compare_runs, format_comparison
from simgrasp.analysis.regression import (
    RegressionSpec,
    Verdict,
    judge,
    read_baseline,
    write_baseline,
)
from simgrasp.analysis.report import read_trials
from simgrasp.bench.clutter import print_scene_progress, run_clutter_benchmark, scene_list
from simgrasp.bench.protocol import get_protocol
from simgrasp.bench.ray_backend import RayBackend
from simgrasp.bench.run_folder import FolderMode
from simgrasp.bench.runner import (
    RunOrigin,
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


@dataclass(frozen=True)
class Execution:
    """How a run executes, whatever it runs.

    Attributes:
        mode: what to do with rows already in the run folder.
        workers: processes (or, with ``backend``, Ray actors; None: one per cluster CPU).
        backend: a Ray backend, or None for this machine's processes.
        progress: print a line per finished trial (scene) to standard error.
        save_media: write each trial's view and a side-camera video under ``media/``.
    """

    mode: FolderMode = FolderMode.NEW
    workers: int | None = 1
    backend: RayBackend | None = None
    progress: bool = False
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
) -> dict:
    """Run ``policy`` (named ``label``) on ``trials`` per object (scenes, under a clutter
    protocol) seeded by ``origin.seed`` into ``run_dir``; return the run's summary."""
    seed = origin.seed or 0
    if config.protocol.clutter:
        if execution.backend is not None:
            raise UserError("clutter scenes run on this machine's workers: use --backend local")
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
            workers=execution.workers or 1,
            policy_spec=policy_spec,
        )
    return run_benchmark(
        trial_list(objects, trials, seed),
        label,
        policy,
        run_dir,
        config,
        progress=print_progress() if execution.progress else None,
        mode=execution.mode,
        calibration=calibration,
        save_media=execution.save_media,
        origin=origin,
        workers=execution.workers,
        policy_spec=policy_spec,
        backend=execution.backend,
    )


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
) -> dict:
    """Run each ``(label, spec, policy)`` on the identical single-object trial list (objects,
    poses and calibration draw) into ``out/<label>``; write and return the comparison
    (``compare.json``, ``compare.md``). ``origin(spec)`` gives each run's origin (its seed is
    the run seed); ``announce`` gets one line per policy as its run starts."""
    labels = [label for label, _, _ in policies]
    if len(policies) < 2:
        raise UserError("compare needs at least two policies or checkpoints")
    if len(set(labels)) != len(labels):
        raise UserError(f"policies must have distinct names, got {', '.join(labels)}")
    if config.protocol.clutter:
        raise UserError(
            "compare pairs single-object trials (protocols paper, ideal); run clutter "
            "scenes with 'simgrasp run --protocol clutter'"
        )
    seed = origin(policies[0][1]).seed or 0
    calibration = protocol_calibration(config, seed)
    runs = {}
    for label, spec, policy in policies:
        announce(f"{label} ({len(objects) * trials} trials) -> {out / label}")
        run_policy(
            objects, trials, config, label, policy, out / label, execution, origin(spec), spec,
            calibration,
        )  # fmt: skip
        runs[label] = read_trials(out / label)
    comparison = compare_runs(runs, scope)
    write_text_atomically(out / "compare.json", json.dumps(comparison, indent=2) + "\n")
    write_text_atomically(out / "compare.md", format_comparison(comparison))
    return comparison


def run_regression(
    label: str,
    policy_spec: str,
    policy: Policy,
    baseline: Path,
    run_dir: Path,
    update: bool = False,
    execution: Execution = Execution(),
    origin: Callable[[int], RunOrigin] = lambda seed: RunOrigin(seed=seed),
) -> Verdict | None:
    """Run the regression trial list of the baseline file ``baseline`` with ``policy`` into
    ``run_dir`` and judge it against the baseline; with ``update``, run the default trial
    list and write the baseline instead (returns None). ``origin(seed)`` gives the run's
    origin for the baseline's seed."""
    spec = RegressionSpec(policy=label)
    if not update:
        spec, baseline_successes, baseline_trials = read_baseline(baseline)
    summary = run_policy(
        load_library().select(spec.objects),
        spec.trials,
        TrialConfig(protocol=get_protocol(spec.protocol)),
        label,
        policy,
        run_dir,
        execution,
        origin(spec.seed),
        policy_spec,
    )
    successes, trials = summary["overall"]["successes"], summary["overall"]["trials"]
    if update:
        write_baseline(baseline, spec, successes, trials)
        return None
    return judge(successes, trials, baseline_successes, baseline_trials)
