"""Native mesh steps in a child process, so one bad mesh cannot end a run.

CoACD (and qhull under it) is native code: on some meshes it crashes the process (SIGSEGV)
or runs for many minutes. :func:`run_isolated` runs such a step in a fresh ``spawn``-ed
process with a time limit and turns a crash, a timeout or an exception into
:class:`IsolatedStepError`, whose message says what happened.
"""

from __future__ import annotations

import multiprocessing
import signal
import traceback
from collections.abc import Callable
from typing import Any

#: Default time limit of one isolated step [s].
DEFAULT_TIMEOUT_S = 120.0


class IsolatedStepError(RuntimeError):
    """A step run by :func:`run_isolated` crashed, timed out or raised; the message says
    which, in words for a warning line."""


def _child(connection, function: Callable[..., Any], args: tuple) -> None:
    result: tuple[str, Any] | tuple[str, str, str]
    try:
        result = ("ok", function(*args))
    except BaseException as error:  # noqa: BLE001 - everything goes back to the parent
        result = ("raised", f"{type(error).__name__}: {error}", traceback.format_exc())
    connection.send(result)
    connection.close()


def run_isolated(function: Callable[..., Any], args: tuple, timeout_s: float) -> Any:
    """``function(*args)`` computed in a child process; its (picklable) result.

    Args:
        function: a module-level function (the child imports it by name).
        args: its picklable arguments.
        timeout_s: the child is killed after this long [s].

    Raises:
        IsolatedStepError: the child was killed by a signal or exited without a result
            (a native crash), ran past ``timeout_s``, or ``function`` raised.
    """
    context = multiprocessing.get_context("spawn")
    receiver, sender = context.Pipe(duplex=False)
    process = context.Process(target=_child, args=(sender, function, args), daemon=True)
    process.start()
    sender.close()
    try:
        if not receiver.poll(timeout_s):
            if process.is_alive():
                raise IsolatedStepError(f"took longer than {timeout_s:g} s and was stopped")
            raise IsolatedStepError(f"crashed ({_exit_reason(process)})")
        try:
            outcome = receiver.recv()
        except EOFError:
            process.join(5.0)
            raise IsolatedStepError(f"crashed ({_exit_reason(process)})") from None
    finally:
        if process.is_alive():
            process.kill()
        process.join(5.0)
        receiver.close()
    if outcome[0] == "raised":
        raise IsolatedStepError(f"failed ({outcome[1]})")
    return outcome[1]


def _exit_reason(process: multiprocessing.process.BaseProcess) -> str:
    process.join(5.0)
    code = process.exitcode
    if code is not None and code < 0:
        return f"killed by {signal.Signals(-code).name}"
    return f"exit code {code}"
