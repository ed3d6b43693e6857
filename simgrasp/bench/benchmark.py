"""The benchmark as one Python object: what ``simgrasp run`` does, for a notebook or a script.

>>> import simgrasp
>>> bench = simgrasp.Benchmark(objects="unseen", trials=2)
>>> result = bench.run("pca")                       # any policy spec, or a Policy object
>>> result.success_rate, result.rows[0].failure     # typed rows: TrialRecord

A run writes the same run folder the CLI writes (``out``, or a fresh temporary folder), with
the same lock, ``run.json`` and resume semantics, and returns its rows and summary.
"""

from __future__ import annotations

import tempfile
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from simgrasp.analysis.record import TrialRecord
from simgrasp.analysis.report import read_trials
from simgrasp.bench.protocol import DEFAULT_PROTOCOL, get_protocol
from simgrasp.bench.ray_backend import RayBackend
from simgrasp.bench.run_folder import FolderMode
from simgrasp.bench.runner import RunOrigin, TrialSpec, trial_list
from simgrasp.bench.runs import Execution, run_policy
from simgrasp.bench.trial import TrialConfig
from simgrasp.objects.asset import ObjectAsset
from simgrasp.policies.base import Policy
from simgrasp.sim.clutter import ClutterConfig


@dataclass(frozen=True)
class RunResult:
    """A finished run: its folder, its rows and its summary (``summary.json``'s dict).

    Attributes:
        run_dir: the run folder.
        rows: every trial's (or clutter attempt's) :class:`TrialRecord`, in order.
        summary: the summary :func:`simgrasp.analysis.report.write_report` wrote.
    """

    run_dir: Path
    rows: list[TrialRecord]
    summary: dict

    @property
    def successes(self) -> int:
        return sum(r.success for r in self.rows)

    @property
    def success_rate(self) -> float:
        """Successes over rows (attempts in a clutter run); NaN for none."""
        return self.successes / len(self.rows) if self.rows else float("nan")


@dataclass(frozen=True)
class Benchmark:
    """Objects x trials under a protocol, seeded: a run's trial list and its settings.

    Attributes:
        objects: a library selection (``"all"``, ``"familiar"``, ``"unseen"``, a category, a
            comma list of names) or the assets themselves (e.g. ``load_objects_dir(...)[0]``).
        trials: trials per object (scenes, under the ``clutter`` protocol).
        seed: the run seed every trial's seed derives from.
        protocol: a protocol name (``paper``, ``ideal``, ``clutter``).
        config: the whole :class:`TrialConfig` (its protocol wins over ``protocol``).
    """

    objects: str | Sequence[ObjectAsset] = "all"
    trials: int = 10
    seed: int = 0
    protocol: str = DEFAULT_PROTOCOL
    config: TrialConfig | None = field(default=None)

    def trial_config(self) -> TrialConfig:
        if self.config is not None:
            return self.config
        protocol = get_protocol(self.protocol)
        return TrialConfig(protocol=protocol, clutter=ClutterConfig() if protocol.clutter else None)

    def assets(self) -> list[ObjectAsset]:
        if isinstance(self.objects, str):
            from simgrasp.objects import load_library

            return load_library().select(self.objects)
        return list(self.objects)

    def trial_list(self) -> list[TrialSpec]:
        """The single-object trial list (``[]`` under a clutter protocol: see scenes)."""
        return trial_list(self.assets(), self.trials, self.seed)

    def run(
        self,
        policy: Policy | str,
        out: Path | str | None = None,
        label: str | None = None,
        resume: bool = False,
        workers: int | None = 1,
        backend: RayBackend | None = None,
    ) -> RunResult:
        """Run ``policy`` (a :class:`Policy`, or a spec as ``--policy`` takes) into ``out``
        (default: a new temporary folder); ``resume`` continues a run folder; ``workers``
        processes run the trials (a Policy object must then be picklable), or with a
        :class:`~simgrasp.bench.ray_backend.RayBackend`, that many Ray actors (None: one per
        CPU of the cluster; single-object protocols only)."""
        from simgrasp.policies.registry import make_policy, parse_policy_spec

        source, policy_spec = None, None
        if isinstance(policy, str):
            policy_spec = policy
            spec = parse_policy_spec(policy)
            label, source, policy = label or spec.label, spec.source, make_policy(policy)
        label = label or policy.name
        run_dir = Path(out) if out is not None else Path(tempfile.mkdtemp(prefix="simgrasp-"))
        mode = FolderMode.RESUME if resume else FolderMode.NEW
        origin = RunOrigin(seed=self.seed, policy_source=source)
        execution = Execution(mode=mode, workers=workers, backend=backend)
        summary = run_policy(
            self.assets(), self.trials, self.trial_config(), label, policy, run_dir, execution,
            origin, policy_spec,
        )  # fmt: skip
        return RunResult(run_dir, read_trials(run_dir), summary)
