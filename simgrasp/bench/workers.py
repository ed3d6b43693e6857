"""Trials on several worker processes of one machine (``--workers N``).

The run's parent process keeps the run folder (lock, ``run.json``, appends, resume): it is
the one writer. Each worker is a *spawned* process (fresh: its own MuJoCo, EGL context and
torch) holding a policy built once from its spec (or the pickled policy object), and runs
tasks the parent hands it: one object's pending trials, or one clutter scene. Results come
back in the order the tasks were submitted, so ``trials.jsonl`` holds the rows in the same
order as a one-process run, and the rows are the same (every trial has its own seed; a
learned policy pins torch to one thread in every process, :mod:`simgrasp.policies.learned`).

Each worker keeps to one thread of native code (OpenBLAS, OpenMP, Mesa's llvmpipe renderer:
their thread counts are set to 1 in the environment the workers start with, unless the
user set them): N workers then share N cores without oversubscribing them. Measured on 240
trials of the shipped detector with 2 workers: the same rows, 6 % less wall time.

A worker that dies (``kill -9``, out of memory, a crash in native code) breaks the pool: the
run stops with a one-line error after writing every row already received, and ``--resume``
runs the rest. A worker killed by a fatal signal (a segfault, glibc's abort on a corrupted
heap) first prints the Python stack of each of its threads to standard error
(:mod:`faulthandler`), so the crash names the call it happened in.
A worker that cannot build its policy fails the run with that error, in one line.
"""

from __future__ import annotations

import faulthandler
import multiprocessing
import os
import pickle
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from typing import Any, TypeVar

from simgrasp.errors import UserError
from simgrasp.policies.base import Policy
from simgrasp.policies.isolation import IsolatedPolicy

T = TypeVar("T")

#: The worker's policy (set by :func:`_start_worker`), or the error that building it raised.
_WORKER_POLICY: Policy | None = None
_WORKER_ERROR: str | None = None


def _start_worker(policy_spec: str | None, policy_bytes: bytes | None) -> None:
    global _WORKER_POLICY, _WORKER_ERROR
    faulthandler.enable()
    try:
        if policy_spec is not None:
            from simgrasp.policies import make_policy

            _WORKER_POLICY = make_policy(policy_spec)
        else:
            assert policy_bytes is not None
            _WORKER_POLICY = pickle.loads(policy_bytes)
    except Exception as error:  # noqa: BLE001 - reported by the parent, in one line
        _WORKER_ERROR = f"{type(error).__name__}: {error}"


def _run_task(task: Callable[[Policy], T]) -> T | _WorkerFailed:
    if _WORKER_POLICY is None:
        return _WorkerFailed(_WORKER_ERROR or "the worker has no policy")
    return task(_WORKER_POLICY)


class _WorkerFailed:
    """A worker's answer when it could not build its policy."""

    def __init__(self, reason: str) -> None:
        self.reason = reason


def policy_payload(policy: Policy, policy_spec: str | None) -> tuple[str | None, bytes | None]:
    """What a worker builds its policy from: the spec when there is one, else the pickled
    policy (an :class:`~simgrasp.policies.isolation.IsolatedPolicy` always: it pickles as
    its spec and time limits, and starts its own child process in the worker); a
    :class:`UserError` when the policy cannot be sent to another process."""
    if policy_spec is not None and not isinstance(policy, IsolatedPolicy):
        return policy_spec, None
    try:
        return None, pickle.dumps(policy)
    except Exception as error:  # noqa: BLE001 - pickle raises many types
        raise UserError(
            f"policy {getattr(policy, 'name', policy)!r} cannot be sent to worker processes "
            f"({type(error).__name__}: {error}); give it as a spec (a name, a checkpoint, or "
            "package.module:factory) or use one worker"
        ) from None


def run_in_workers(
    tasks: Sequence[Callable[[Policy], T]],
    workers: int,
    policy: Policy,
    policy_spec: str | None,
) -> Iterator[T]:
    """Each task's result, in the order of ``tasks``, computed on ``workers`` spawned
    processes; at most ``2 * workers`` tasks are in flight. Tasks must be picklable
    (module-level functions bound with :func:`functools.partial`)."""
    spec, payload = policy_payload(policy, policy_spec)
    context = multiprocessing.get_context("spawn")
    with (
        _one_native_thread_each(),
        ProcessPoolExecutor(
            max_workers=workers,
            mp_context=context,
            initializer=_start_worker,
            initargs=(spec, payload),
        ) as pool,
    ):
        pending: deque[Future[Any]] = deque()
        queue = iter(tasks)
        try:
            for task in queue:
                pending.append(pool.submit(_run_task, task))
                if len(pending) >= 2 * workers:
                    yield _result(pending.popleft())
            while pending:
                yield _result(pending.popleft())
        finally:
            for future in pending:
                future.cancel()


#: Thread counts of native libraries, set to 1 for the workers (unless already set).
NATIVE_THREAD_VARIABLES = (
    "OPENBLAS_NUM_THREADS",
    "OMP_NUM_THREADS",
    "MKL_NUM_THREADS",
    "LP_NUM_THREADS",
)


@contextmanager
def _one_native_thread_each() -> Iterator[None]:
    """While active, processes started from here get one native thread each (the variables
    of :data:`NATIVE_THREAD_VARIABLES` the user left unset are set to 1, then removed)."""
    added = [name for name in NATIVE_THREAD_VARIABLES if name not in os.environ]
    os.environ.update({name: "1" for name in added})
    try:
        yield
    finally:
        for name in added:
            os.environ.pop(name, None)


def _result(future: Future[Any]) -> Any:
    try:
        result = future.result()
    except BrokenProcessPool:
        raise UserError(
            "a worker process died (killed, or out of memory); the rows received so far are "
            "kept: continue with --resume"
        ) from None
    if isinstance(result, _WorkerFailed):
        raise UserError(f"a worker could not build its policy: {result.reason}")
    return result
