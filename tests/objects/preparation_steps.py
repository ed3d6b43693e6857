"""Decomposition steps for the preparation tests, module-level so a spawned child imports them
by name: one that counts its calls in a file and then kills its own process with SIGSEGV, as
CoACD's native code does on some real meshes."""

from __future__ import annotations

import os
import signal
from dataclasses import dataclass
from pathlib import Path

import trimesh


@dataclass(frozen=True)
class CallLog:
    """Where a step appends one line per call (``path``, a file name as text)."""

    path: str


def segfaulting_step(mesh: trimesh.Trimesh, log: CallLog) -> list[trimesh.Trimesh]:
    with Path(log.path).open("a") as f:
        f.write(f"{len(mesh.faces)}\n")
    os.kill(os.getpid(), signal.SIGSEGV)
    return []  # not reached: the signal ends the process


def calls(log: CallLog) -> int:
    """How many times a step logging to ``log`` ran."""
    path = Path(log.path)
    return len(path.read_text().splitlines()) if path.is_file() else 0


def allocate_bytes(count: int) -> int:
    """Allocate ``count`` bytes (a child over its memory limit raises MemoryError)."""
    return len(bytearray(count))
