"""Module-level steps for the child-process tests (a spawned child imports them by name):
a real segmentation fault, a step that never ends, and a decomposition that crashes on
non-convex meshes, as CoACD does on some real-world meshes."""

from __future__ import annotations

import ctypes
import time

import trimesh

from simgrasp.objects.decompose import convex_decomposition


def segfault() -> None:
    ctypes.string_at(0)  # reads address 0: SIGSEGV


def sleep_forever() -> None:
    time.sleep(3600)


def fail(message: str) -> None:
    raise ValueError(message)


def add(a: int, b: int) -> int:
    return a + b


def crash_on_non_convex(mesh: trimesh.Trimesh) -> list[trimesh.Trimesh]:
    if not mesh.is_convex:
        segfault()
    return convex_decomposition(mesh)
