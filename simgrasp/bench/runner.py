"""Many trials: the run's trial list, progress, and the run folder on disk.

Each finished trial is appended to ``trials.jsonl`` at once (fsynced), so a run that stops
midway keeps every trial it finished; ``mode=FolderMode.RESUME`` skips the trials already in
the folder after checking that they were run with the same inputs (:mod:`.run_folder`).
``summary.json`` and ``table.md`` are derived from the rows by :mod:`simgrasp.analysis.report`.
"""

from __future__ import annotations

import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path
from typing import TextIO

import numpy as np

from simgrasp.analysis.record import TrialRecord
from simgrasp.analysis.report import TRIALS_FILE, summarize, write_report
from simgrasp.bench.ray_backend import RayBackend, run_on_ray
from simgrasp.bench.run_folder import FolderMode, RunFolder, open_run_folder, run_inputs
from simgrasp.bench.run_limits import check_run_size, check_seed, check_trials
from simgrasp.bench.trial import ObjectSession, TrialConfig, run_trial, trial_header, trial_seed
from simgrasp.bench.workers import run_in_workers
from simgrasp.errors import RunInterrupted, UserError
from simgrasp.grasp.outcome import Failure
from simgrasp.objects.asset import ObjectAsset
from simgrasp.policies.base import Policy
from simgrasp.policies.isolation import IsolatedPolicy, limits_record
from simgrasp.sim.calibration import Calibration, run_calibration


@dataclass(frozen=True)
class TrialSpec:
    """One entry of a run's trial list."""

    asset: ObjectAsset
    trial: int
    seed: int


@dataclass(frozen=True)
class RunOrigin:
    """What the caller knows of a run beyond its trial list, for ``run.json`` and messages.

    Attributes:
        seed: the run seed the trial seeds were derived from (recorded; None if unknown).
        policy_source: a learned policy's checkpoint file (its sha256 is recorded).
        resume_hint: the exact command that continues the run, shown when it stops.
        command: the command line that started the run (recorded in ``run.json``).
    """

    seed: int | None = None
    policy_source: Path | None = None
    resume_hint: str | None = None
    command: str | None = None


def trial_list(objects: Sequence[ObjectAsset], trials: int, run_seed: int) -> list[TrialSpec]:
    """Every object's trials ``0 .. trials-1``, each with its own derived seed; a
    :class:`UserError` for counts or seeds outside :mod:`.run_limits`."""
    check_trials(trials, "trials")
    check_seed(run_seed, "seed")
    check_run_size(len(objects), trials)
    return [
        TrialSpec(asset, i, trial_seed(run_seed, asset.name, i))
        for asset in objects
        for i in range(trials)
    ]


@dataclass(frozen=True)
class Progress:
    """Where a run stands after one more trial.

    Attributes:
        done: trials finished, including those kept from before a resume.
        total: trials in the run.
        successes: successes among the ``done`` trials.
        row: the record of the trial just finished.
        elapsed_s: wall time since this process started the run [s].
        done_here: trials this process has run (``done`` less those kept from before).
    """

    done: int
    total: int
    successes: int
    row: TrialRecord
    elapsed_s: float
    done_here: int = 1

    @property
    def trials_per_minute(self) -> float:
        return 60.0 * self.done_here / max(self.elapsed_s, 1e-9)

    @property
    def eta_s(self) -> float:
        """Seconds left at the rate so far."""
        return (self.total - self.done) * self.elapsed_s / max(self.done_here, 1)


ProgressFn = Callable[[Progress], None]


def print_progress(stream: TextIO | None = None, live: bool | None = None) -> ProgressFn:
    """A progress callback for ``stream`` (default: the standard error of the moment): on a
    terminal (``live`` None: when ``stream`` is one) one line rewritten in place, with a bar,
    the running success rate, the rate [trials/min], the time left and the last trial; else
    (or ``live=False``, ``--verbose``) one such line per finished trial."""

    def report(p: Progress) -> None:
        out = stream or sys.stderr
        failure = p.row.failure
        outcome = "success" if failure is None else failure.value
        rates = (
            f"running success {100 * p.successes / p.done:5.1f}%  ({p.elapsed_s:6.1f} s, "
            f"{p.trials_per_minute:5.1f}/min, ETA {p.eta_s / 60:5.1f} min)"
        )
        if out.isatty() if live is None else live:
            filled = PROGRESS_BAR * p.done // max(p.total, 1)
            bar = "#" * filled + "." * (PROGRESS_BAR - filled)
            last = f"last: {p.row.object} #{p.row.trial} {outcome}"
            end = "\n" if p.done == p.total else ""
            print(
                f"\r[{bar}] {p.done}/{p.total} {rates}  {last}\x1b[K", end=end, file=out, flush=True
            )
            return
        print(
            f"[{p.done:>4}/{p.total}] {p.row.object:<18} #{p.row.trial:<3} {outcome:<18} {rates}",
            file=out,
            flush=True,
        )

    return report


#: Characters of the live progress bar.
PROGRESS_BAR = 24


#: Mixed into the run seed for the calibration's sensor noise (its own stream).
CALIBRATION_STREAM = 0xCA1B


def protocol_calibration(
    config: TrialConfig, run_seed: int, draw: int | None = None
) -> Calibration:
    """The run's camera calibration: the markers seen through the protocol's depth sensor
    and a noisy image (noise seeded by ``run_seed``, and by ``draw`` for one of several
    draws), or rendered exactly under a protocol without ``sensed_calibration``.

    Draw 0 of a run of several is the run's single draw of one-draw runs: numpy's
    ``SeedSequence`` ignores trailing zero words, so ``[stream, seed, 0]`` seeds as
    ``[stream, seed]`` (tested)."""
    if not config.protocol.sensed_calibration:
        return replace(run_calibration(config.world), draw=draw)
    stream = [CALIBRATION_STREAM, int(run_seed)] + ([] if draw is None else [int(draw)])
    rng = np.random.default_rng(stream)
    return replace(run_calibration(config.world, config.depth_sensor, rng), draw=draw)


def run_benchmark(
    specs: Sequence[TrialSpec],
    policy_name: str,
    policy: Policy,
    run_dir: Path,
    config: TrialConfig = TrialConfig(),
    progress: ProgressFn | None = None,
    mode: FolderMode = FolderMode.NEW,
    calibration: Calibration | None = None,
    save_media: bool = False,
    origin: RunOrigin = RunOrigin(),
    workers: int | None = 1,
    policy_spec: str | None = None,
    backend: RayBackend | None = None,
) -> dict:
    """Run ``specs`` with ``policy`` into the run folder ``run_dir``; return the summary.

    The folder is opened with :func:`~simgrasp.bench.run_folder.open_run_folder` (locked, its
    ``run.json`` written or, with ``mode=RESUME``, checked; finished trials are skipped).
    Trials are run object by object so each object's world is built once. An exception that
    escapes a trial is recorded as a failed row with its message (the traceback goes to
    ``errors.log``) and the run goes on. SIGINT or SIGTERM end the run after the current
    trial (a second one discards it): the report is written for the rows done and
    :class:`~simgrasp.errors.RunInterrupted` raised. ``save_media`` writes each trial's view
    with its grasps and a side-camera video into ``run_dir/media/``. With ``workers`` > 1,
    each object's pending trials run on one of that many spawned processes
    (:mod:`.workers`), each building its policy from ``policy_spec`` (or the pickled
    ``policy``); the rows are the same, in the same order. With a Ray ``backend``, the
    tasks go to ``workers`` Ray actors instead (None: one per CPU of the cluster;
    :mod:`.ray_backend`).
    """
    if config.protocol.clutter:
        raise ValueError("a clutter protocol runs scenes: use bench.clutter.run_clutter_benchmark")
    if backend is not None and save_media:
        raise UserError("--save-media writes media on this machine: run it without --backend ray")
    trial_keys = [[s.asset.name, s.trial, s.seed] for s in specs]
    inputs = run_inputs(
        [s.asset for s in specs], trial_keys, policy_name, origin.policy_source, config, origin.seed
    )
    calibration = calibration or protocol_calibration(config, origin.seed or 0)
    started = time.perf_counter()

    def batches(folder: RunFolder) -> Iterator[list[TrialRecord]]:
        done_keys = {r.key for r in folder.rows}
        pending = [s for s in specs if (s.asset.name, s.trial) not in done_keys]
        settings = (policy_name, config, calibration, folder.path, save_media)
        if backend is not None:
            run_chunk = partial(
                _trial_chunk, policy_name=policy_name, config=config, calibration=calibration,
                save_media=False,
            )  # fmt: skip
            # An isolated policy travels as itself (its spec and time limits): each actor
            # starts its own child process with the run's --policy-timeout.
            ray_spec = None if isinstance(policy, IsolatedPolicy) else policy_spec
            chunks: Iterator[list[TrialRecord]] = run_on_ray(
                _object_chunks(pending), run_chunk, policy, ray_spec, backend, workers,
                folder.path / "errors.log",
            )  # fmt: skip
        elif (workers or 1) > 1:
            tasks = [partial(_trial_chunk, chunk, *settings) for chunk in _object_chunks(pending)]
            chunks = run_in_workers(tasks, workers or 1, policy, policy_spec)
        else:
            chunks = ([r] for r in run_trials(pending, policy_name, policy, *settings[1:]))
        done, successes = len(folder.rows), sum(r.success for r in folder.rows)
        here = 0
        for chunk in chunks:
            for record in chunk:
                done, successes, here = done + 1, successes + record.success, here + 1
                if progress is not None:
                    elapsed = time.perf_counter() - started
                    progress(Progress(done, len(specs), successes, record, elapsed, here))
            yield chunk

    def done(folder: RunFolder) -> str:
        return f"{len(folder.rows)} of {len(specs)} trials"

    return run_into_folder(
        Path(run_dir), inputs, mode, calibration, origin, batches, done, policy, policy_spec
    )


#: Most trials of one object in one worker task (what a dead worker can take with it).
TRIALS_PER_TASK = 10


def _object_chunks(specs: Sequence[TrialSpec]) -> list[list[TrialSpec]]:
    """``specs`` in runs of consecutive trials of one object, at most
    :data:`TRIALS_PER_TASK` each (one world built per task)."""
    chunks: list[list[TrialSpec]] = []
    for spec in specs:
        if chunks and chunks[-1][0].asset == spec.asset and len(chunks[-1]) < TRIALS_PER_TASK:
            chunks[-1].append(spec)
        else:
            chunks.append([spec])
    return chunks


def _trial_chunk(
    chunk: Sequence[TrialSpec],
    policy_name: str,
    config: TrialConfig,
    calibration: Calibration,
    run_dir: Path,
    save_media: bool,
    policy: Policy,
) -> list[TrialRecord]:
    """A worker task: the records of ``chunk``'s trials, run with the worker's ``policy``."""
    return list(run_trials(chunk, policy_name, policy, config, calibration, run_dir, save_media))


def run_into_folder(
    run_dir: Path,
    inputs: dict,
    mode: FolderMode,
    calibration: Calibration,
    origin: RunOrigin,
    batches: Callable[[RunFolder], Iterator[list[TrialRecord]]],
    done: Callable[[RunFolder], str],
    policy: Policy | None = None,
    policy_spec: str | None = None,
) -> dict:
    """The run loop every kind of run shares: open the run folder (locked; ``run.json``
    written or checked), append each batch of rows that ``batches(folder)`` yields (a
    trial's row, or a clutter scene's rows: written together), write the report, and end
    early on SIGINT/SIGTERM after the batch in progress, raising
    :class:`~simgrasp.errors.RunInterrupted` with ``done(folder)`` ("12 of 48 trials").
    Where ``policy`` runs (in a child process, with its time limits) and ``policy_spec`` go
    into run.json."""
    hint = origin.resume_hint or f"the same command with --resume --out {run_dir}"
    opened = open_run_folder(
        run_dir, inputs, mode, hint, calibration.as_dict(), origin.command,
        limits_record(policy), policy_spec,
    )  # fmt: skip
    with opened as folder:
        with _signals_end_the_run() as stop_signal:
            try:
                for batch in batches(folder):
                    folder.append(*batch)
                    if stop_signal() is not None:
                        break
            except UserError as error:  # a worker died: report the rows kept, then say so
                _write_report(folder)
                raise UserError(f"{error} ({done(folder)} done; {hint})") from None
        summary = _write_report(folder)
        signal_number = stop_signal()
        if signal_number is not None:
            raise RunInterrupted(
                signal_number,
                f"stopped by {signal.Signals(signal_number).name} after {done(folder)} "
                f"(report written for those); continue with: {hint}",
            )
    return summary


def run_trials(
    pending: Sequence[TrialSpec],
    policy_name: str,
    policy: Policy,
    config: TrialConfig,
    calibration: Calibration,
    run_dir: Path,
    save_media: bool,
) -> Iterator[TrialRecord]:
    """The record of each pending trial, in order; an object's world is built once.

    This is the run's one error boundary: an exception that escapes a trial becomes that
    trial's ``trial_error`` row (an object whose world cannot be built, ``object_error``
    rows), its traceback goes to ``errors.log``, and the run goes on."""
    session: ObjectSession | None = None
    session_error: Exception | None = None
    try:
        for spec in pending:
            if session is None or session.asset != spec.asset:
                if session is not None:
                    session.close()
                session, session_error = None, None
                try:
                    session = ObjectSession(
                        spec.asset, config, run_dir / "media" if save_media else None
                    )
                except Exception as error:  # noqa: BLE001 - this object's rows record it
                    session_error = error
                    _log_error(run_dir, spec)
            if session is None:
                yield _error_row(
                    spec, policy_name, config, calibration, Failure.OBJECT_ERROR, session_error
                )
                continue
            try:
                yield run_trial(
                    session, spec.trial, spec.seed, policy_name, policy, calibration, config
                )
            except Exception as error:  # noqa: BLE001 - recorded, the run goes on
                _log_error(run_dir, spec)
                yield _error_row(spec, policy_name, config, calibration, Failure.TRIAL_ERROR, error)
    finally:
        if session is not None:
            session.close()


def _log_error(run_dir: Path, spec: TrialSpec) -> None:
    with (run_dir / "errors.log").open("a") as log:
        log.write(f"{spec.asset.name} #{spec.trial}:\n{traceback.format_exc()}\n")


@contextmanager
def _signals_end_the_run() -> Iterator[Callable[[], int | None]]:
    """While active, SIGINT/SIGTERM only set a flag (read by the yielded function); a second
    signal raises KeyboardInterrupt at once. Outside the main thread nothing changes."""
    received: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield lambda: None
        return

    def handler(signal_number: int, frame: object) -> None:
        del frame
        if received:
            raise KeyboardInterrupt
        received.append(signal_number)

    previous = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield lambda: received[0] if received else None
    except KeyboardInterrupt:  # a second signal: the trial in progress is discarded
        if not received:
            received.append(signal.SIGINT)
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


def _write_report(folder: RunFolder) -> dict:
    if not folder.rows:
        return summarize([])
    try:
        return write_report(folder.path, folder.rows)
    except OSError as error:
        raise UserError(
            f"cannot write the report in {folder.path} ({error.strerror or error}); the "
            f"{len(folder.rows)} trials done are kept in {TRIALS_FILE}; make room, then "
            f"continue with: {folder.resume_hint}"
        ) from None


def _error_row(
    spec: TrialSpec,
    policy_name: str,
    config: TrialConfig,
    calibration: Calibration,
    failure: Failure,
    error: Exception | None,
) -> TrialRecord:
    header = trial_header(spec.asset, spec.trial, spec.seed, policy_name, config, calibration)
    return TrialRecord(**header, failure=failure, error=f"{type(error).__name__}: {error}")
