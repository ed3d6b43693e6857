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

from simgrasp.analysis.draws import read_run
from simgrasp.analysis.record import TrialRecord
from simgrasp.bench import run_limits
from simgrasp.bench.protocol import DEFAULT_PROTOCOL, get_protocol
from simgrasp.bench.ray_backend import RayBackend
from simgrasp.bench.run_folder import FolderMode
from simgrasp.bench.runner import RunOrigin, TrialSpec, trial_list
from simgrasp.bench.runs import Execution, default_calibrations, run_policy
from simgrasp.bench.trial import TrialConfig
from simgrasp.errors import UserError
from simgrasp.objects.asset import ObjectAsset
from simgrasp.policies.base import Policy
from simgrasp.policies.isolation import DEFAULT_CALL_TIMEOUT_S, IsolatedPolicy, PolicyLimits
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
        calibrations: camera calibration draws the trials are spread over (None: as
            ``simgrasp run``, :func:`~simgrasp.bench.runs.default_calibrations`).
    """

    objects: str | Sequence[ObjectAsset] = "all"
    trials: int = 10
    seed: int = 0
    protocol: str = DEFAULT_PROTOCOL
    config: TrialConfig | None = field(default=None)
    calibrations: int | None = None

    def __post_init__(self) -> None:
        _check_settings(self)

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
        policy_timeout_s: float = DEFAULT_CALL_TIMEOUT_S,
    ) -> RunResult:
        """Run ``policy`` (a :class:`Policy`, or a spec as ``--policy`` takes) into ``out``
        (default: a new temporary folder); ``resume`` continues a run folder; ``workers``
        processes run the trials (a Policy object must then be picklable), or with a
        :class:`~simgrasp.bench.ray_backend.RayBackend`, that many Ray actors (None: one per
        CPU of the cluster; single-object protocols only). An outside policy spec runs in a
        child process whose calls may take ``policy_timeout_s`` each (``--policy-timeout``);
        arguments are checked with the command line's messages, before anything is written."""
        from simgrasp.policies.registry import make_policy, parse_policy_spec

        _check_run_arguments(policy, workers, backend, policy_timeout_s)

        source, policy_spec = None, None
        if isinstance(policy, str):
            policy_spec = policy
            spec = parse_policy_spec(policy)
            source, policy = spec.source, make_policy(policy, PolicyLimits(policy_timeout_s))
            label = label or spec.given_label
        label = label or policy.name
        run_dir = Path(out) if out is not None else Path(tempfile.mkdtemp(prefix="simgrasp-"))
        mode = FolderMode.RESUME if resume else FolderMode.NEW
        origin = RunOrigin(seed=self.seed, policy_source=source)
        execution = Execution(mode=mode, workers=workers, backend=backend)
        config = self.trial_config()
        calibrations = self.calibrations or default_calibrations(self.trials, config)
        summary = run_policy(
            self.assets(), self.trials, config, label, policy, run_dir, execution,
            origin, policy_spec, calibrations=calibrations,
        )  # fmt: skip
        if policy_spec is not None and isinstance(policy, IsolatedPolicy):
            policy.close()  # the child process this run started
        return RunResult(run_dir, read_run(run_dir), summary)


def _check_settings(bench: Benchmark) -> None:
    """A :class:`UserError` for a :class:`Benchmark` setting the command line refuses."""
    if isinstance(bench.objects, str):
        if not bench.objects.strip():
            raise UserError("objects is empty; give a library selection or a list of assets")
    elif not isinstance(bench.objects, Sequence) or not all(
        isinstance(a, ObjectAsset) for a in bench.objects
    ):
        raise UserError(
            "objects must be a library selection ('all', 'familiar', 'unseen', a category, "
            f"a comma list of names) or a list of ObjectAsset, got {bench.objects!r}"
        )
    elif not bench.objects:
        raise UserError("objects is an empty list; give at least one ObjectAsset")
    run_limits.check_trials(bench.trials, "trials")
    run_limits.check_seed(bench.seed, "seed")
    if bench.config is None:
        if not isinstance(bench.protocol, str):
            raise UserError(f"protocol must be a protocol name, got {bench.protocol!r}")
        get_protocol(bench.protocol)
    elif not isinstance(bench.config, TrialConfig):
        raise UserError(f"config must be a TrialConfig or None, got {bench.config!r}")
    if bench.calibrations is not None:
        run_limits.whole_number(bench.calibrations, "calibrations", 1, run_limits.MAX_TRIALS)


def _check_run_arguments(
    policy: object, workers: object, backend: object, policy_timeout_s: object
) -> None:
    """A :class:`UserError` for an argument of :meth:`Benchmark.run` the command line refuses."""
    if not isinstance(policy, (str, Policy)):
        raise UserError(
            "policy must be a spec (a name such as 'pca', a checkpoint file, or "
            f"package.module:factory) or a Policy object, got {policy!r}"
        )
    if backend is not None and not isinstance(backend, RayBackend):
        raise UserError(f"backend must be a RayBackend or None, got {backend!r}")
    if workers is not None:  # None: one per CPU of a Ray cluster (one process without)
        run_limits.check_workers(workers, "workers")
    run_limits.check_seconds(policy_timeout_s, "policy_timeout_s")
