"""Native mesh steps in a child process, so one bad mesh cannot end a run.

CoACD (and qhull under it) is native code: on some meshes it crashes the process (SIGSEGV)
or runs for many minutes. :func:`run_isolated` runs such a step in a fresh ``spawn``-ed
process with a wall-clock limit (and, optionally, limits on its CPU time and its address
space) and turns a crash, a timeout, running out of CPU time or memory, or an exception into
:class:`IsolatedStepError`, whose message says what happened.

A CPU-time limit (``RLIMIT_CPU``: the kernel sends ``SIGXCPU``) measures a step's own work,
so it stops the same steps on an idle machine and on one shared with other jobs; the
wall-clock limit then only catches a child that hangs without computing.
"""

from __future__ import annotations

import math
import multiprocessing
import resource
import signal
import traceback
from collections.abc import Callable
from typing import Any

#: Default time limit of one isolated step [s].
DEFAULT_TIMEOUT_S = 120.0


class IsolatedStepError(RuntimeError):
    """A step run by :func:`run_isolated` crashed, timed out or raised; the message says
    which, in words for a warning line."""


def children_cpu_s() -> float:
    """CPU time used so far by this process's finished (waited-for) children [s]."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _child(
    connection,
    function: Callable[..., Any],
    args: tuple,
    memory_limit_bytes: int | None,
    cpu_limit_s: float | None,
) -> None:
    result: tuple[str, Any] | tuple[str, str, str]
    try:
        if memory_limit_bytes is not None:
            resource.setrlimit(resource.RLIMIT_AS, (memory_limit_bytes, memory_limit_bytes))
        if cpu_limit_s is not None:  # counted from now: the child's start-up is not the step's
            usage = resource.getrusage(resource.RUSAGE_SELF)
            soft = math.ceil(usage.ru_utime + usage.ru_stime + cpu_limit_s)
            resource.setrlimit(resource.RLIMIT_CPU, (soft, soft + 5))
        result = ("ok", function(*args))
    except MemoryError:
        result = ("memory", "", traceback.format_exc())
    except BaseException as error:  # noqa: BLE001 - everything goes back to the parent
        result = ("raised", f"{type(error).__name__}: {error}", traceback.format_exc())
    connection.send(result)
    connection.close()


def run_isolated(
    function: Callable[..., Any],
    args: tuple,
    timeout_s: float,
    memory_limit_bytes: int | None = None,
    cpu_limit_s: float | None = None,
) -> Any:
    """``function(*args)`` computed in a child process; its (picklable) result.

    Args:
        function: a module-level function (the child imports it by name).
        args: its picklable arguments.
        timeout_s: the child is killed after this long [s].
        memory_limit_bytes: the child's address-space limit (``RLIMIT_AS``) [bytes]; None
            for none. Python allocations past it raise ``MemoryError``; native code usually
            aborts.
        cpu_limit_s: the CPU time the step may use (``RLIMIT_CPU``, from when the child has
            started) [s]; None for no limit.

    Raises:
        IsolatedStepError: the child was killed by a signal or exited without a result
            (a native crash), ran past ``timeout_s`` or ``cpu_limit_s``, ran out of
            ``memory_limit_bytes``, or ``function`` raised.
    """
    context = multiprocessing.get_context("spawn")
    receiver, sender = context.Pipe(duplex=False)
    process = context.Process(
        target=_child,
        args=(sender, function, args, memory_limit_bytes, cpu_limit_s),
        daemon=True,
    )
    process.start()
    sender.close()
    try:
        if not receiver.poll(timeout_s):
            if process.is_alive():
                raise IsolatedStepError(f"took longer than {timeout_s:.3g} s and was stopped")
            raise _died(process, cpu_limit_s)
        try:
            outcome = receiver.recv()
        except EOFError:
            raise _died(process, cpu_limit_s) from None
    finally:
        if process.is_alive():
            process.kill()
        process.join(5.0)
        receiver.close()
    if outcome[0] == "memory":
        limit = "" if memory_limit_bytes is None else f" {memory_limit_bytes / 2**30:g} GiB"
        raise IsolatedStepError(f"needed more than the{limit} memory it may use")
    if outcome[0] == "raised":
        raise IsolatedStepError(f"failed ({outcome[1]})")
    return outcome[1]


def _died(process: multiprocessing.process.BaseProcess, cpu_limit_s: float | None) -> Exception:
    """The error of a child that ended without a result: out of CPU time, or crashed."""
    reason = _exit_reason(process)
    if cpu_limit_s is not None and reason == "killed by SIGXCPU":
        return IsolatedStepError(f"used more than {cpu_limit_s:.3g} s of CPU time and was stopped")
    return IsolatedStepError(f"crashed ({reason})")


def _exit_reason(process: multiprocessing.process.BaseProcess) -> str:
    process.join(5.0)
    code = process.exitcode
    if code is not None and code < 0:
        return f"killed by {signal.Signals(-code).name}"
    return f"exit code {code}"
