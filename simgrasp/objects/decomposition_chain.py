"""A convex decomposition that does not give up on the first failure: a chain of methods,
each in its own child process, the first whose parts pass wins.

CoACD is native code that crashes (SIGSEGV) on some meshes and runs for minutes on others;
a crash or a timeout says nothing about the object. :func:`decompose_with_fallback` tries the
steps of a chain in order, each with :func:`~simgrasp.objects.isolated.run_isolated` under
what is left of one CPU-time limit, and takes the first result whose parts are usable
(:func:`parts_problem`). :data:`DEFAULT_CHAIN` is CoACD with the library's settings, V-HACD,
CoACD with its own preprocessing and another seed, and the convex hull (one part: contact on
concave regions is then approximate, and the caller warns). Its settings were chosen on
training shapes, never on benchmark objects (``scripts/user_meshes/choose_chain.py``,
``results/user_meshes/chain_choice.md``).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import trimesh

from simgrasp.objects.decompose import (
    CoacdSettings,
    HullSettings,
    VhacdSettings,
    coacd_parts,
    hull_parts,
    vhacd_parts,
)
from simgrasp.objects.isolated import IsolatedStepError, children_cpu_s, run_isolated

#: The method name of the convex-hull step: its objects' collision is approximate.
HULL_METHOD = "convex_hull"
#: Usable parts hold at least this share of the mesh's volume (overlaps count twice).
MIN_VOLUME_COVERED = 0.5
#: Usable parts stay within the mesh's bounding box grown by this share of its diagonal.
MAX_OVERHANG = 0.1
#: CPU time of the limit kept back for the chain's last step (the hull) while the others run
#: [s].
LAST_STEP_RESERVE_S = 10.0
#: A step is not started with less CPU time than this [s].
MIN_STEP_S = 3.0
#: A child may take this many times its CPU-time limit, plus :data:`WALL_MARGIN_S`, of wall
#: clock before it counts as hung (other jobs share the CPU).
WALL_PER_CPU = 5.0
WALL_MARGIN_S = 60.0


@dataclass(frozen=True)
class DecompositionStep:
    """One method of a chain.

    Attributes:
        method: its name in warnings, ``run.json`` and rows, e.g. ``"coacd"``.
        decompose: a module-level function ``decompose(mesh, settings) -> list[Trimesh]``
            (a child process imports it by name).
        settings: its frozen settings (part of the preparation cache's key).
        max_s: the most CPU time this step may use, if less is left of the mesh's limit [s].
    """

    method: str
    decompose: Callable[[trimesh.Trimesh, Any], list[trimesh.Trimesh]]
    settings: Any
    max_s: float

    def key(self) -> dict[str, Any]:
        """What identifies the step's result: its function, settings and time cap."""
        function = f"{self.decompose.__module__}.{self.decompose.__qualname__}"
        return {"method": self.method, "function": function, "settings": asdict(self.settings),
                "max_s": self.max_s}  # fmt: skip


#: CoACD as the library uses it; V-HACD (voxels: no input triangle reaches its search, so
#: CoACD's crashes on a mesh's triangles do not carry over); CoACD remeshing the input first,
#: with another seed; the hull, which cannot fail. Ordered by the volume IoU of their parts
#: on training shapes, each capped well above its time there
#: (results/user_meshes/chain_choice.md): CoACD IoU 0.96-0.98 in 11-15 s, V-HACD 0.95-0.96 in
#: 6-10 s, preprocessed CoACD 0.83-0.91 in 55-71 s, the hull 0.55-0.58 (2-core CPU, loaded).
DEFAULT_CHAIN: tuple[DecompositionStep, ...] = (
    DecompositionStep("coacd", coacd_parts, CoacdSettings(), max_s=60.0),
    DecompositionStep("vhacd", vhacd_parts, VhacdSettings(), max_s=30.0),
    DecompositionStep(
        "coacd_preprocessed",
        coacd_parts,
        CoacdSettings(preprocess=True, preprocess_resolution=50, seed=1),
        max_s=60.0,
    ),
    DecompositionStep(HULL_METHOD, hull_parts, HullSettings(), max_s=30.0),
)


@dataclass(frozen=True)
class Decomposition:
    """The collision geometry a chain produced.

    Attributes:
        parts: the convex parts.
        method: the step that produced them.
        seconds: that step's wall-clock time, child start included [s].
        failures: one ``"<method> <what happened>"`` per earlier step that failed.
    """

    parts: list[trimesh.Trimesh]
    method: str
    seconds: float
    failures: tuple[str, ...]


class DecompositionFailed(RuntimeError):
    """Every step of the chain failed; the message lists what each did."""


def wall_limit_s(cpu_limit_s: float) -> float:
    """The wall-clock limit of a child given ``cpu_limit_s`` of CPU time [s]: it only catches
    a child that hangs without computing, on a machine shared with other jobs."""
    return WALL_PER_CPU * cpu_limit_s + WALL_MARGIN_S


def decompose_with_fallback(
    mesh: trimesh.Trimesh,
    chain: tuple[DecompositionStep, ...],
    cpu_limit_s: float,
    memory_limit_bytes: int | None = None,
) -> Decomposition:
    """The first usable parts of ``mesh`` from the steps of ``chain``, each in a child
    process limited to ``memory_limit_bytes`` and to its ``max_s`` of CPU time or what is
    left of ``cpu_limit_s`` less :data:`LAST_STEP_RESERVE_S` [s], whichever is less. The last
    step (the last resort) always runs, for its ``max_s``, so a mesh's decomposition can
    exceed ``cpu_limit_s`` by at most that.

    Raises:
        DecompositionFailed: every step crashed, timed out, raised or gave unusable parts,
            or the time ran out before the last step.
    """
    used_before_s = children_cpu_s()
    failures: list[str] = []
    for number, step in enumerate(chain, start=1):
        left_s = cpu_limit_s - (children_cpu_s() - used_before_s)
        if number == len(chain):  # the last resort runs whatever is left
            step_limit_s = step.max_s
        else:
            step_limit_s = min(step.max_s, left_s - LAST_STEP_RESERVE_S)
        if step_limit_s < MIN_STEP_S:
            failures.append(f"{step.method} not tried (the {cpu_limit_s:.0f} s limit was spent)")
            continue
        started = time.monotonic()
        try:
            parts = run_isolated(
                _decompose_arrays,
                (step.decompose, step.settings, mesh.vertices, mesh.faces),
                wall_limit_s(step_limit_s),
                memory_limit_bytes,
                cpu_limit_s=step_limit_s,
            )
        except IsolatedStepError as error:
            failures.append(f"{step.method} {error}")
            continue
        seconds = time.monotonic() - started
        problem = parts_problem(mesh, parts)
        if problem is not None:
            failures.append(f"{step.method} gave unusable parts ({problem})")
            continue
        return Decomposition(parts, step.method, round(seconds, 2), tuple(failures))
    raise DecompositionFailed("; ".join(failures))


def parts_problem(mesh: trimesh.Trimesh, parts: list[trimesh.Trimesh]) -> str | None:
    """Why ``parts`` cannot stand for ``mesh``'s collision geometry, or None if they can:
    none, a non-finite vertex, less than :data:`MIN_VOLUME_COVERED` of its volume, or a part
    beyond its bounding box by more than :data:`MAX_OVERHANG` of its diagonal."""
    if not parts:
        return "no parts"
    vertices = np.concatenate([np.asarray(p.vertices) for p in parts])  # (V, 3)
    if not np.all(np.isfinite(vertices)):
        return "a part has NaN or infinite vertices"
    covered = sum(abs(float(p.volume)) for p in parts) / abs(float(mesh.volume))
    if covered < MIN_VOLUME_COVERED:
        return f"they hold {100 * covered:.0f}% of the mesh's volume"
    low, high = mesh.bounds
    margin_m = MAX_OVERHANG * float(np.linalg.norm(high - low))
    if np.any(vertices < low - margin_m) or np.any(vertices > high + margin_m):
        return "a part reaches beyond the mesh's bounding box"
    return None


def _decompose_arrays(
    decompose: Callable[[trimesh.Trimesh, Any], list[trimesh.Trimesh]],
    settings: Any,
    vertices: np.ndarray,
    faces: np.ndarray,
) -> list[trimesh.Trimesh]:
    """``decompose`` of the mesh ``(vertices, faces)`` with ``settings``: what a child runs."""
    return decompose(trimesh.Trimesh(vertices, faces, process=False), settings)
