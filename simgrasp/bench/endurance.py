"""The endurance benchmark: many seeded trials in one process, counting crashes and memory.

``simgrasp endurance`` runs every object of the library with each policy in turn (one run
folder per policy) and samples the process's resident memory after every trial. A crash is
a row whose failure is an error (``physics_error``, ``policy_error``, ``object_error``,
``trial_error``) or an
exception that ends the run; memory is flat when the resident set grows by less than
``flat_growth_mb`` between the end of the first object and the end of the run.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from simgrasp.analysis.report import read_trials
from simgrasp.bench.run_folder import FolderMode
from simgrasp.bench.runner import Progress, RunOrigin, run_benchmark, trial_list
from simgrasp.bench.trial import TrialConfig
from simgrasp.grasp.outcome import Failure
from simgrasp.objects.asset import ObjectAsset
from simgrasp.output_paths import write_text_atomically
from simgrasp.policies import make_policy
from simgrasp.policies.registry import policy_label, policy_source

#: Failures that are errors of the software, not outcomes of a grasp.
ERROR_FAILURES = frozenset(
    {Failure.PHYSICS_ERROR, Failure.POLICY_ERROR, Failure.OBJECT_ERROR, Failure.TRIAL_ERROR}
)


def resident_memory_mb() -> float:
    """This process's resident set size [MB] (``VmRSS`` of ``/proc/self/status``)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return float("nan")


@dataclass(frozen=True)
class EnduranceResult:
    """What one endurance run measured, by policy label.

    Attributes:
        trials: trials run, all policies together.
        errors: rows whose failure is in :data:`ERROR_FAILURES`.
        successes: successful trials.
        memory_mb: resident memory after the policy's first object and after its last trial
            [MB].
        growth_mb_per_100_trials: least-squares slope of resident memory over the policy's
            trials after its first object [MB per 100 trials]; loading the policy (a model,
            a thread pool) and the first object's world are not counted as growth.
        wall_s: wall time of the whole benchmark [s].
    """

    trials: int
    errors: dict[str, int]
    successes: dict[str, int]
    memory_mb: dict[str, tuple[float, float]]
    growth_mb_per_100_trials: dict[str, float]
    wall_s: float


def run_endurance(
    objects: list[ObjectAsset],
    trials_per_object: int,
    policies: list[str],
    out_dir: Path,
    seed: int = 0,
    log: Callable[[str], None] = print,
) -> EnduranceResult:
    """Run ``trials_per_object`` trials of every object with each policy into
    ``out_dir/<policy label>/``, sampling memory after each trial; write
    ``out_dir/endurance.json`` and return the result."""
    started = time.perf_counter()
    specs = trial_list(objects, trials_per_object, seed)
    errors: dict[str, int] = {}
    successes: dict[str, int] = {}
    memory: dict[str, tuple[float, float]] = {}
    growth: dict[str, float] = {}
    built = [(spec, make_policy(spec)) for spec in policies]  # a bad one fails before any trial
    for spec, policy in built:
        label = policy_label(spec)
        samples: list[float] = []

        def sample(progress: Progress, samples: list[float] = samples) -> None:
            samples.append(resident_memory_mb())
            if progress.done % 50 == 0 or progress.done == progress.total:
                log(
                    f"{progress.row.policy}: {progress.done}/{progress.total} trials, "
                    f"{samples[-1]:.0f} MB resident, {time.perf_counter() - started:.0f} s"
                )

        run_benchmark(
            specs,
            label,
            policy,
            out_dir / label,
            TrialConfig(),
            progress=sample,
            mode=FolderMode.OVERWRITE,
            origin=RunOrigin(seed=seed, policy_source=policy_source(spec)),
        )
        records = read_trials(out_dir / label)
        errors[label] = sum(r.failure in ERROR_FAILURES for r in records)
        successes[label] = sum(r.success for r in records)
        after_first = samples[trials_per_object - 1 :]
        memory[label] = (round(after_first[0], 1), round(after_first[-1], 1))
        slope = np.polyfit(np.arange(len(after_first)), after_first, 1)[0]
        growth[label] = round(float(slope) * 100.0, 3) if len(after_first) > 1 else 0.0
    result = EnduranceResult(
        trials=len(specs) * len(policies),
        errors=errors,
        successes=successes,
        memory_mb=memory,
        growth_mb_per_100_trials=growth,
        wall_s=round(time.perf_counter() - started, 1),
    )
    write_text_atomically(out_dir / "endurance.json", json.dumps(asdict(result), indent=2) + "\n")
    return result
