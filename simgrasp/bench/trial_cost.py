"""Where a trial's time goes, and how many trials a minute a machine runs at 1..N workers.

:class:`WorkMeter` times the four kinds of work a trial is made of while trials run in this
process: physics (``mujoco.mj_step``, counted in steps), inverse kinematics
(``mink.solve_ik``, one QP each), rendering (the off-screen renderer's passes) and the
policy's call. Each kind's time is *exclusive*: the oracle's policy call executes grasps, and
the physics, IK and renders inside it count as physics, IK and render, not as policy. What
is left of a trial's wall time is ``other``: the control loop, the sensor model, the grasp
point, the judgement. The meter wraps those functions for the duration of
:meth:`WorkMeter.installed` only (a profiler's hook; nothing is changed in what they
compute: the rows are the same as without it, tested).

Throughput is measured separately, without the meter: the same trial list run into a
scratch run folder with :func:`~simgrasp.bench.runner.run_benchmark` at each worker count,
its whole wall time (world building, workers' start-up and policy loading included).
"""

from __future__ import annotations

import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mink
import mujoco
import numpy as np

from simgrasp.bench.runner import RunOrigin, TrialSpec, protocol_calibration, run_benchmark
from simgrasp.bench.trial import ObjectSession, TrialConfig, run_trial
from simgrasp.policies.base import Policy
from simgrasp.sim.offscreen import OffscreenRenderer

#: The kinds of work a trial's time is split into, in table order (``other`` is the rest).
WORK_KINDS = ("physics", "ik", "render", "policy")
#: What the units of each kind are called in the table.
UNITS = {"physics": "steps", "ik": "solves", "render": "passes", "policy": "calls"}


@dataclass
class WorkTally:
    """One kind of work: how often it ran and its exclusive time.

    Attributes:
        calls: Python calls made.
        units: units of work (physics: steps, as ``nstep`` counts them; else calls).
        seconds: wall time spent in it, less the measured work nested inside [s].
    """

    calls: int = 0
    units: int = 0
    seconds: float = 0.0


class WorkMeter:
    """Exclusive wall time and counts of each kind of :data:`WORK_KINDS`."""

    def __init__(self) -> None:
        self.tally = {kind: WorkTally() for kind in WORK_KINDS}
        #: The measured time of work nested in each call in progress, innermost last [s].
        self._nested: list[float] = []

    def wrap(self, kind: str, fn: Callable[..., Any], units: Callable[..., int] | None = None):
        """``fn`` with its calls counted and timed as ``kind``; ``units(*args, **kwargs)``
        gives the units of one call (default 1)."""

        def metered(*args: Any, **kwargs: Any) -> Any:
            start = time.perf_counter()
            self._nested.append(0.0)
            try:
                return fn(*args, **kwargs)
            finally:
                elapsed = time.perf_counter() - start
                nested = self._nested.pop()
                tally = self.tally[kind]
                tally.calls += 1
                tally.units += 1 if units is None else units(*args, **kwargs)
                tally.seconds += elapsed - nested
                if self._nested:
                    self._nested[-1] += elapsed

        return metered

    @contextmanager
    def installed(self) -> Iterator[WorkMeter]:
        """Meter physics, IK and rendering in this process while the block runs."""
        targets: list[tuple[object, str, str, Callable[..., int] | None]] = [
            (mujoco, "mj_step", "physics", _physics_steps),
            (mink, "solve_ik", "ik", None),
            (OffscreenRenderer, "rgb", "render", None),
            (OffscreenRenderer, "depth_and_segmentation", "render", None),
        ]
        originals = [(owner, name, getattr(owner, name)) for owner, name, _, _ in targets]
        try:
            for (owner, name, kind, units), (_, _, fn) in zip(targets, originals, strict=True):
                setattr(owner, name, self.wrap(kind, fn, units))
            yield self
        finally:
            for owner, name, fn in originals:
                setattr(owner, name, fn)

    def metered_policy(self, policy: Policy) -> Policy:
        """``policy`` with its calls metered as ``policy`` (its name and privilege kept)."""
        return _MeteredPolicy(policy, self.wrap("policy", policy))


def _physics_steps(model: object, data: object, nstep: int = 1) -> int:
    del model, data
    return int(nstep)


@dataclass(frozen=True)
class _MeteredPolicy:
    inner: Policy
    call: Callable[..., Any]

    @property
    def name(self) -> str:
        return self.inner.name

    @property
    def privileged(self) -> bool:
        return bool(getattr(self.inner, "privileged", False))

    def __call__(self, view: Any, rng: np.random.Generator) -> Any:
        return self.call(view, rng)


@dataclass(frozen=True)
class TrialCost:
    """The mean cost of one trial, from a metered in-process run.

    Attributes:
        trials: trials measured; ``successes`` among them.
        trial_s: mean wall time of a trial (its record's ``total``) [s].
        per_trial: each kind of work's mean units and exclusive seconds per trial, and
            ``other`` (the rest of the trial's wall time).
        setup_s_per_object: mean time to build an object's world and ground truth [s].
    """

    trials: int
    successes: int
    trial_s: float
    per_trial: dict[str, dict[str, float]]
    setup_s_per_object: float


def measure_trial_cost(
    specs: Sequence[TrialSpec],
    policy_name: str,
    policy: Policy,
    config: TrialConfig,
    run_seed: int = 0,
) -> TrialCost:
    """Run ``specs`` in this process with the :class:`WorkMeter` installed (no run folder;
    the calibration is the run's of ``run_seed``, as in a run)."""
    meter = WorkMeter()
    calibration = protocol_calibration(config, run_seed)
    metered = meter.metered_policy(policy)
    trial_s, successes, setup_s, objects = 0.0, 0, 0.0, 0
    session: ObjectSession | None = None
    try:
        for spec in specs:
            if session is None or session.asset != spec.asset:
                if session is not None:
                    session.close()
                start = time.perf_counter()
                session = ObjectSession(spec.asset, config)
                setup_s, objects = setup_s + time.perf_counter() - start, objects + 1
            with meter.installed():
                start = time.perf_counter()
                record = run_trial(
                    session, spec.trial, spec.seed, policy_name, metered, calibration, config
                )
                trial_s += time.perf_counter() - start
            successes += record.success
    finally:
        if session is not None:
            session.close()
    n = max(len(specs), 1)
    per_trial = {
        kind: {"units": t.units / n, "seconds": t.seconds / n} for kind, t in meter.tally.items()
    }
    measured = sum(v["seconds"] for v in per_trial.values())
    per_trial["other"] = {"units": 0.0, "seconds": trial_s / n - measured}
    return TrialCost(len(specs), successes, trial_s / n, per_trial, setup_s / max(objects, 1))


@dataclass(frozen=True)
class Throughput:
    """A whole run of the trial list at one worker count.

    Attributes:
        workers: worker processes (1: in this process).
        wall_s: the run's wall time, world building and worker start-up included [s].
        trials: trials run.
    """

    workers: int
    wall_s: float
    trials: int

    @property
    def trials_per_minute(self) -> float:
        return 60.0 * self.trials / self.wall_s


def measure_throughput(
    specs: Sequence[TrialSpec],
    policy_name: str,
    policy: Policy,
    policy_spec: str,
    config: TrialConfig,
    worker_counts: Sequence[int],
    run_seed: int = 0,
) -> list[Throughput]:
    """Run ``specs`` once per worker count into a scratch run folder (deleted after);
    each worker builds its policy from ``policy_spec``."""
    results = []
    for workers in worker_counts:
        with tempfile.TemporaryDirectory(prefix="simgrasp-bench-") as scratch:
            start = time.perf_counter()
            run_benchmark(
                specs,
                policy_name,
                policy,
                Path(scratch) / "run",
                config,
                workers=workers,
                policy_spec=policy_spec,
                origin=RunOrigin(seed=run_seed),
            )
            results.append(Throughput(workers, time.perf_counter() - start, len(specs)))
    return results


def trial_cost_report(
    cost: TrialCost, throughput: Sequence[Throughput], about: dict[str, Any]
) -> dict[str, Any]:
    """The JSON document of ``simgrasp bench trials``: ``about`` (policy, protocol,
    objects, machine), the per-trial cost, and the throughput at each worker count."""
    one = next((t for t in throughput if t.workers == 1), None)
    return {
        **about,
        "trials": cost.trials,
        "successes": cost.successes,
        "trial_s": cost.trial_s,
        "setup_s_per_object": cost.setup_s_per_object,
        "per_trial": cost.per_trial,
        "throughput": [
            {
                "workers": t.workers,
                "wall_s": t.wall_s,
                "trials_per_minute": t.trials_per_minute,
                "wall_ratio_to_1_worker": None if one is None else t.wall_s / one.wall_s,
            }
            for t in throughput
        ],
    }


def format_trial_cost(report: dict[str, Any]) -> str:
    """The report as text: one line per kind of work, then one per worker count."""
    n = report["trials"]
    lines = [
        f"policy {report['policy']}, protocol {report['protocol']}, {n} trials "
        f"({report['successes']} successes), machine: {report['machine']}",
        f"mean trial {1e3 * report['trial_s']:.0f} ms; world and ground truth per object "
        f"{1e3 * report['setup_s_per_object']:.0f} ms (not in the trial)",
        f"{'work':<8} {'units/trial':>16} {'per unit':>12} {'ms/trial':>9} {'share':>6}",
    ]
    for kind, cost in report["per_trial"].items():
        ms = 1e3 * cost["seconds"]
        share = 100.0 * cost["seconds"] / report["trial_s"]
        if kind == "other":
            units, per_unit = "control loop etc.", ""
        else:
            units = f"{cost['units']:.1f} {UNITS[kind]}"
            per = cost["seconds"] / cost["units"] if cost["units"] else 0.0
            per_unit = f"{1e6 * per:.0f} us" if kind == "physics" else f"{1e3 * per:.2f} ms"
        lines.append(f"{kind:<8} {units:>16} {per_unit:>12} {ms:>9.1f} {share:>5.0f}%")
    for t in report["throughput"]:
        ratio = t["wall_ratio_to_1_worker"]
        lines.append(
            f"{t['workers']} worker(s): {t['trials_per_minute']:.1f} trials/min "
            f"({t['wall_s']:.1f} s wall"
            + ("" if ratio is None else f", {ratio:.2f} x the 1-worker wall time")
            + ")"
        )
    return "\n".join(lines)
