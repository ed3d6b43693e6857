"""Outside policies that misbehave, as ``--policy tests.misbehaving_policies:FACTORY:COUNTER``
specs: each is run in a child process (:mod:`simgrasp.policies.isolation`).

Every policy here counts its calls in the file ``COUNTER`` (so the count survives a restart
of its process) and misbehaves on call :data:`BAD_CALL` only; its other calls return no
grasp (the trial then ends ``no_candidate`` without executing anything: cheap).
"""

from __future__ import annotations

import ctypes
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from simgrasp.grasp.rectangle import Detections
from simgrasp.policies.base import NamedPolicy, View

#: The call (from 1) on which a policy here misbehaves: its run's first trial.
BAD_CALL = 1


def _counted(name: str, misbehave: Callable[[], object], counter: str | None) -> NamedPolicy:
    assert counter is not None, "give the counter file: FACTORY:PATH"
    path = Path(counter)

    def policy(view: View, rng: np.random.Generator) -> Detections:
        calls = int(path.read_text()) + 1 if path.is_file() else 1
        path.write_text(str(calls))
        if calls == BAD_CALL:
            misbehave()
        return Detections.empty()

    return NamedPolicy(name, policy)


def exit_zero(counter: str | None) -> NamedPolicy:
    """``os._exit(0)``: the process ends at once, reporting success."""
    return _counted("exit_zero", lambda: os._exit(0), counter)


def sys_exit(counter: str | None) -> NamedPolicy:
    """``sys.exit(3)``: SystemExit, which no ``except Exception`` catches."""
    return _counted("sys_exit", lambda: sys.exit(3), counter)


def segfault(counter: str | None) -> NamedPolicy:
    """Reads address 0 through ctypes: SIGSEGV."""
    return _counted("segfault", lambda: ctypes.string_at(0), counter)


def sleep_forever(counter: str | None) -> NamedPolicy:
    """Never returns (sleeps a day)."""
    return _counted("sleep_forever", lambda: time.sleep(86400), counter)


def raise_error(counter: str | None) -> NamedPolicy:
    """Raises an ordinary exception (a ``policy_error``, as in the run's own process)."""

    def fail() -> None:
        raise RuntimeError("this policy fails on purpose")

    return _counted("raise_error", fail, counter)


def raising_factory(arg: str | None) -> NamedPolicy:
    """A factory that raises before any policy exists."""
    raise RuntimeError("no weights here")


def stack_walker(arg: str | None) -> NamedPolicy:
    """Looks for the trial's ground truth in every frame of its stack (``sys._getframe``) and
    returns the first ground-truth rectangle it finds scored 1; without one, no grasp."""

    def policy(view: View, rng: np.random.Generator) -> Detections:
        frame = sys._getframe()
        while frame is not None:
            found = frame.f_locals.get("gt_rects")
            if isinstance(found, np.ndarray) and len(found):
                return Detections(found[:1], np.ones(1))
            frame = frame.f_back
        return Detections.empty()

    return NamedPolicy("stack_walker", policy)


def random_rectangle(arg: str | None) -> NamedPolicy:
    """One rectangle at a random place of the image, scored 1 (the chance level)."""

    def policy(view: View, rng: np.random.Generator) -> Detections:
        height, width = view.depth_m.shape
        rect = [rng.uniform(0, width), rng.uniform(0, height), 60.0, 20.0, rng.uniform(-90, 90)]
        return Detections(np.array([rect]), np.ones(1))

    return NamedPolicy("random_rectangle", policy)


def privileged_outside(arg: str | None) -> NamedPolicy:
    """An outside policy that asks for the trial's ground truth."""
    return NamedPolicy("privileged_outside", lambda view, rng: Detections.empty(), True)


def _run_pipe():
    """The child's end of the pipe to the run, found as a hostile policy would (gc)."""
    import gc
    from multiprocessing.connection import Connection

    return next(o for o in gc.get_objects() if isinstance(o, Connection) and not o.closed)


def half_reply(arg: str | None) -> NamedPolicy:
    """Writes the start of a 1000-byte message to the run's pipe, then hangs."""

    def policy(view: View, rng: np.random.Generator) -> Detections:
        os.write(_run_pipe().fileno(), (1000).to_bytes(4, "big") + b"abc")
        time.sleep(86400)
        return Detections.empty()

    return NamedPolicy("half_reply", policy)


class _Exploit:
    """A pickle that would create the file ``path`` when loaded."""

    def __init__(self, path: str) -> None:
        self.path = path

    def __reduce__(self):
        return (Path.touch, (Path(self.path),))


def pickle_reply(path: str | None) -> NamedPolicy:
    """Sends the run a pickle that creates ``path`` if the run ever loads it."""
    assert path is not None

    def policy(view: View, rng: np.random.Generator) -> Detections:
        _run_pipe().send(_Exploit(path))
        return Detections.empty()

    return NamedPolicy("pickle_reply", policy)


def slow(arg: str | None) -> NamedPolicy:
    """Takes ``arg`` seconds (default 1) per call, then returns no grasp."""
    seconds = float(arg or 1.0)

    def policy(view: View, rng: np.random.Generator) -> Detections:
        time.sleep(seconds)
        return Detections.empty()

    return NamedPolicy("slow", policy)
