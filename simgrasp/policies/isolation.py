"""A policy that is not simgrasp's own runs in a child process: it cannot end, hang or cheat
a run.

:class:`IsolatedPolicy` is a :class:`~simgrasp.policies.base.Policy` whose calls go to a
*spawned* child process (a fresh interpreter: nothing of the trial's world, ground truth or
stack is in it). The child builds the policy from its spec, then answers one call at a
time: it is sent the :class:`~simgrasp.policies.base.View` (never a ``PrivilegedView``) and
the policy's random stream, and sends back only the policy's output, as plain arrays
(:mod:`.wire`, never a pickle).

What a misbehaving policy costs is its own trial, as a :class:`PolicyFault` the trial
records:

- a call that raises, or returns something that is not an output: ``policy_error``;
- a call longer than ``call_timeout_s``: the child is killed, ``policy_timeout``;
- a child that exits (``os._exit``, ``sys.exit``), crashes (a segfault) or is killed during a
  call: ``policy_crashed``, with its exit status (negative: the signal's number).

After a timeout or a crash the next call starts a fresh child. A factory that raises (or
exits, or hangs past ``start_timeout_s``) when the policy is first built is a one-line
:class:`~simgrasp.errors.UserError`, before any trial runs.

The child ignores SIGINT and SIGTERM (Ctrl-C, or a CI job's cancel, reaches the whole
process group: the run ends after its trial, and that trial must not be recorded as a
crash) and is killed with SIGKILL when its owner closes it, exits, or dies (Linux's
parent-death signal).
"""

from __future__ import annotations

import ctypes
import multiprocessing
import signal
import sys
import threading
from collections.abc import Callable
from dataclasses import asdict, dataclass
from multiprocessing import util
from multiprocessing.connection import Connection
from multiprocessing.process import BaseProcess
from typing import Any

import numpy as np

from simgrasp.errors import UserError
from simgrasp.grasp.outcome import Failure
from simgrasp.grasp.pose import GraspPoses
from simgrasp.grasp.rectangle import Detections
from simgrasp.policies.base import Policy, View, is_privileged
from simgrasp.policies.wire import (
    Reply,
    WireError,
    decode_reply,
    encode_error,
    encode_output,
    encode_ready,
)

#: Default time limit of one policy call [s] (``--policy-timeout``).
DEFAULT_CALL_TIMEOUT_S = 60.0
#: Default time limit for the child to build its policy (import, load weights) [s].
DEFAULT_START_TIMEOUT_S = 300.0
#: Largest reply accepted from the child [bytes]; a larger one is the call's policy_error.
MAX_REPLY_BYTES = 64 << 20
#: Seconds a closed child gets to end on its own before it is killed.
_CLOSE_GRACE_S = 1.0

#: Builds a policy from its spec in the child (``simgrasp.policies.registry.build_policy``).
PolicyBuilder = Callable[[str], Policy]


@dataclass(frozen=True)
class PolicyLimits:
    """The time limits of an isolated policy.

    Attributes:
        call_timeout_s: longest one call may take [s]; past it the child is killed.
        start_timeout_s: longest the child may take to build the policy [s].
    """

    call_timeout_s: float = DEFAULT_CALL_TIMEOUT_S
    start_timeout_s: float = DEFAULT_START_TIMEOUT_S

    def __post_init__(self) -> None:
        for name in ("call_timeout_s", "start_timeout_s"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise UserError(f"{name} must be a number of seconds, got {value!r}")
            if not 0 < value < float("inf"):
                raise UserError(f"{name} must be a finite number above 0, got {value}")


class PolicyFault(Exception):
    """A policy call that gave no output, as its trial records it.

    Attributes:
        failure: ``policy_error``, ``policy_timeout`` or ``policy_crashed``.
        detail: one line for the row's ``error``.
        exit_status: the child's exit status for ``policy_crashed`` (negative: killed by
            that signal), else None.
    """

    def __init__(self, failure: Failure, detail: str, exit_status: int | None = None) -> None:
        super().__init__(detail)
        self.failure = failure
        self.detail = detail
        self.exit_status = exit_status


def exit_description(exit_status: int | None) -> str:
    """``exit status 3``, ``signal SIGSEGV (11)``, or ``an unknown exit status``."""
    if exit_status is None:
        return "an unknown exit status"
    if exit_status < 0:
        try:
            return f"signal {signal.Signals(-exit_status).name} ({-exit_status})"
        except ValueError:
            return f"signal {-exit_status}"
    return f"exit status {exit_status}"


@dataclass
class _Child:
    """A started child and the parent's end of its pipe."""

    process: BaseProcess
    conn: Connection

    def kill(self) -> int | None:
        """Kill the child (SIGKILL), reap it, close the pipe; return its exit status."""
        if self.process.is_alive():
            self.process.kill()
        self.process.join()
        self.conn.close()
        return self.process.exitcode

    def ended(self) -> int | None:
        """The exit status of a child whose pipe closed (reaped; killed if it lingers)."""
        self.process.join(_CLOSE_GRACE_S)
        return self.kill()


class IsolatedPolicy:
    """The policy ``spec`` names, run in a child process (module docstring).

    Built at once: a factory that fails is a :class:`UserError` here. Picklable (as its
    spec, builder and limits), so a worker process given it starts a child of its own.
    """

    privileged = False  # an outside policy sees the View only

    def __init__(
        self, spec: str, build: PolicyBuilder, limits: PolicyLimits = PolicyLimits()
    ) -> None:
        self.spec = spec
        self.limits = limits
        self._build = build
        self._name = ""
        # The live child, in a list the exit finalizer holds without holding this object.
        self._slot: list[_Child] = []
        self._slot.append(self._start_or_raise())
        # Killed at exit by multiprocessing's own finalizers: they run before it SIGTERMs
        # (and joins) daemonic children, in the main process and in a worker process alike
        # (atexit does not run in a worker; the child ignores SIGTERM).
        util.Finalize(self, _kill_all, args=(self._slot,), exitpriority=100)

    @property
    def _child(self) -> _Child | None:
        return self._slot[0] if self._slot else None

    @_child.setter
    def _child(self, child: _Child | None) -> None:
        self._slot[:] = [] if child is None else [child]

    @property
    def name(self) -> str:
        """The name the built policy reports."""
        return self._name

    def __reduce__(self) -> tuple[Any, ...]:
        return (IsolatedPolicy, (self.spec, self._build, self.limits))

    def __call__(self, view: View, rng: np.random.Generator) -> Detections | GraspPoses:
        """The policy's output for ``view``; a :class:`PolicyFault` when it gives none."""
        child = self._child or self._restart()
        plain = View(view.rgb, view.depth_m, view.intrinsics, view.T_robot_camera)
        try:
            child.conn.send((plain, rng))
            reply = decode_reply(_receive(child.conn, self.limits.call_timeout_s))
        except TimeoutError:
            self._discard()
            raise PolicyFault(
                Failure.POLICY_TIMEOUT,
                f"the policy took longer than {self.limits.call_timeout_s:g} s "
                "(--policy-timeout); its process was killed",
            ) from None
        except (EOFError, BrokenPipeError, ConnectionResetError):
            status = child.ended()
            self._child = None
            raise PolicyFault(
                Failure.POLICY_CRASHED,
                f"the policy's process ended during the call ({exit_description(status)})",
                status,
            ) from None
        except (OSError, WireError) as error:  # too long, or not a reply: the pipe is spent
            self._discard()
            raise PolicyFault(Failure.POLICY_ERROR, f"{error}") from None
        except BaseException:  # a second Ctrl-C mid-call: the child's answer is stale
            self._discard()
            raise
        if reply.kind == "error":
            raise PolicyFault(Failure.POLICY_ERROR, reply.text)
        if reply.kind != "output" or reply.output is None:
            self._discard()
            raise PolicyFault(Failure.POLICY_ERROR, f"the policy process sent a {reply.kind}")
        return reply.output

    def close(self) -> None:
        """End the child (it is given a moment, then killed)."""
        child, self._child = self._child, None
        if child is not None:
            child.conn.close()
            child.process.join(_CLOSE_GRACE_S)
            child.kill()

    def __enter__(self) -> IsolatedPolicy:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:  # noqa: BLE001 - at interpreter exit, modules may be gone
            pass

    def _discard(self) -> None:
        child, self._child = self._child, None
        if child is not None:
            child.kill()

    def _restart(self) -> _Child:
        """A fresh child after a timeout or crash; its failure to start costs the call."""
        try:
            child = self._start_or_raise()
        except UserError as error:
            raise PolicyFault(
                Failure.POLICY_CRASHED, f"cannot restart the policy: {error}"
            ) from None
        self._child = child
        return child

    def _start_or_raise(self) -> _Child:
        context = multiprocessing.get_context("spawn")
        parent_end, child_end = context.Pipe(duplex=True)
        process = context.Process(
            target=serve_policy,
            args=(child_end, self.spec, self._build),
            name=f"simgrasp-policy {self.spec}",
            daemon=True,
        )
        process.start()
        child_end.close()  # the child holds the only other end: its exit is our EOF
        child = _Child(process, parent_end)
        reply = self._first_reply(child)
        if reply.kind == "error":
            child.kill()
            text = reply.text if reply.user_error else f"its factory raised {reply.text}"
            raise UserError(text if reply.user_error else f"policy {self.spec!r}: {text}")
        if reply.privileged:
            child.kill()
            raise UserError(
                f"policy {self.spec!r} declares privileged = True: only simgrasp's own "
                "policies (the oracle) read ground truth; an outside policy is given the View"
            )
        self._name = reply.text
        return child

    def _first_reply(self, child: _Child) -> Reply:
        limit_s = self.limits.start_timeout_s
        try:
            reply = decode_reply(_receive(child.conn, limit_s))
        except TimeoutError:
            child.kill()
            raise UserError(f"policy {self.spec!r} was not built within {limit_s:g} s") from None
        except (EOFError, ConnectionResetError):
            status = child.ended()
            raise UserError(
                f"policy {self.spec!r}: its process ended while building the policy "
                f"({exit_description(status)})"
            ) from None
        except (OSError, WireError) as error:
            child.kill()
            raise UserError(f"policy {self.spec!r}: {error}") from None
        if reply.kind not in ("ready", "error"):
            child.kill()
            raise UserError(f"policy {self.spec!r}: its process sent a {reply.kind} first")
        return reply


def _receive(conn: Connection, timeout_s: float) -> bytes:
    """The next message on ``conn`` (at most :data:`MAX_REPLY_BYTES`), read whole within
    ``timeout_s`` (:class:`TimeoutError` otherwise: a child that sent half a message and
    stopped cannot block the run either; killing it ends the reading thread).

    Raises:
        TimeoutError, EOFError (the child's end closed), OSError (a reply too long).
    """
    received: list[bytes | BaseException] = []

    def read() -> None:
        try:
            received.append(conn.recv_bytes(MAX_REPLY_BYTES))
        except BaseException as error:  # noqa: BLE001 - handed to the waiting thread
            received.append(error)

    reader = threading.Thread(target=read, name="simgrasp-policy-reply", daemon=True)
    reader.start()
    reader.join(timeout_s)
    if not received:
        raise TimeoutError
    if isinstance(received[0], BaseException):
        raise received[0]
    return received[0]


def _kill_all(slot: list[_Child]) -> None:
    """Kill the child in ``slot`` (an isolated policy's, at exit or when it is collected)."""
    for child in slot:
        child.kill()
    slot.clear()


def serve_policy(conn: Connection, spec: str, build: PolicyBuilder) -> None:
    """The child's loop: build the policy, say so, then answer calls until the pipe closes.

    A call that raises is answered with its message; one that exits ends the process (the
    parent reads that as a crash)."""
    for stop in (signal.SIGINT, signal.SIGTERM):  # the run decides, after its trial
        signal.signal(stop, signal.SIG_IGN)
    _die_with_parent()
    try:
        policy = build(spec)
        conn.send_bytes(encode_ready(policy.name, is_privileged(policy)))
    except UserError as error:
        conn.send_bytes(encode_error(str(error), user_error=True))
        return
    except Exception as error:  # noqa: BLE001 - the factory's fault, told to the parent
        conn.send_bytes(encode_error(f"{type(error).__name__}: {error}"))
        return
    while True:
        try:
            view, rng = conn.recv()
        except (EOFError, OSError):  # the run closed the pipe, or ended
            return
        try:
            reply = encode_output(policy(view, rng))
        except Exception as error:  # noqa: BLE001 - recorded in the trial's row
            reply = encode_error(f"{type(error).__name__}: {error}")
        conn.send_bytes(reply)


#: ``prctl`` option: the signal a process gets when its parent ends (Linux).
_PR_SET_PDEATHSIG = 1


def _die_with_parent() -> None:
    """Ask Linux to SIGKILL this process when its parent ends (a policy stuck in a call
    would otherwise outlive a killed run); elsewhere the closed pipe ends the loop."""
    if not sys.platform.startswith("linux"):
        return
    try:
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):
        pass


def limits_record(policy: object) -> dict[str, Any]:
    """How ``policy`` runs, for ``run.json``: in a child process with its limits, or in the
    run's own process (simgrasp's own policies)."""
    if isinstance(policy, IsolatedPolicy):
        return {"process": "child", **asdict(policy.limits)}
    return {"process": "run"}
