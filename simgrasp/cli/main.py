"""Entry point of the ``simgrasp`` command.

Each command lives in its own module under :mod:`simgrasp.cli` and exposes
``register(subparsers)``, which adds a sub-parser and sets ``func`` to a callable
taking the parsed arguments and returning an exit code. A :class:`UserError`
raised anywhere becomes a one-line message on stderr and exit code 2; any other exception (a
bug) its traceback and exit code 2 as well, so that exit code 1 is only ever a command's own
verdict (``regress``: a regression).
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys
import traceback
from collections.abc import Sequence
from typing import NoReturn

import simgrasp  # noqa: F401 - sets the MUJOCO_GL default before MuJoCo is imported
from simgrasp.cli.commands import COMMANDS
from simgrasp.errors import RunInterrupted, UserError, opengl_backend_error

#: The exit code of an unexpected exception: like a user error, never a verdict's 1.
INTERNAL_ERROR = 2


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors exit with code 2 and one line of text."""

    def error(self, message: str) -> NoReturn:  # noqa: D401 - argparse API
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser(argv: Sequence[str] = ()) -> argparse.ArgumentParser:
    """The parser for ``argv``: every command's full parser from the module of the command
    ``argv`` names (:mod:`simgrasp.cli.commands`), the others as one help line each, so
    ``simgrasp --help`` imports no command module."""
    parser = _Parser(
        prog="simgrasp",
        description="simgrasp: closed-loop MuJoCo grasp benchmark around the oriented-anchor-box "
        "grasp detector.",
    )
    subparsers = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    chosen = _command_in(argv)
    if chosen in COMMANDS:
        importlib.import_module(COMMANDS[chosen][0]).register(subparsers)
    for name, (_, help_line) in COMMANDS.items():
        if name not in subparsers.choices:
            subparsers.add_parser(name, help=help_line)
    return parser


def _command_in(argv: Sequence[str]) -> str | None:
    """The command ``argv`` names (its first token that is not an option), if any."""
    return next((token for token in argv if not token.startswith("-")), None)


def _load_mujoco() -> None:
    """Import MuJoCo, which loads the OpenGL backend that ``MUJOCO_GL`` names."""
    try:
        import mujoco  # noqa: F401
    except Exception as error:  # noqa: BLE001 - an invalid or broken backend, said in one line
        raise opengl_backend_error(error) from None


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if _command_in(argv) in COMMANDS:  # a command's modules import MuJoCo: check it first
        try:
            _load_mujoco()
        except UserError as error:
            print(f"simgrasp: error: {error}", file=sys.stderr)
            return 2
    args = build_parser(argv).parse_args(argv)
    args.argv = argv
    try:
        return int(args.func(args) or 0)
    except UserError as error:
        print(f"simgrasp {args.command}: error: {error}", file=sys.stderr)
        return 2
    except RunInterrupted as stop:
        print(f"simgrasp {args.command}: {stop}", file=sys.stderr)
        return 128 + stop.signal_number
    except BrokenPipeError:  # the reader went away (`simgrasp objects | head`): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 128 + signal.SIGPIPE
    except KeyboardInterrupt:
        print(f"simgrasp {args.command}: interrupted", file=sys.stderr)
        return 130
    except Exception:  # noqa: BLE001 - a bug, not a user's mistake: its traceback, and code 2
        traceback.print_exc()
        print(f"simgrasp {args.command}: internal error (the traceback above)", file=sys.stderr)
        return INTERNAL_ERROR


if __name__ == "__main__":
    sys.exit(main())
