"""Deterministic OBJ files: the same mesh always gives the same bytes (and sha256)."""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import cast

import numpy as np
import trimesh

#: Decimal places of vertex coordinates in metres (1 um).
_DECIMALS = 6


def obj_bytes(mesh: trimesh.Trimesh) -> bytes:
    """``mesh`` as a minimal OBJ text (``v`` and ``f`` lines, metres, 1 um resolution)."""
    vertices = np.round(np.asarray(mesh.vertices, dtype=float), _DECIMALS) + 0.0  # no -0.0
    lines = [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in np.asarray(mesh.faces)]
    return ("\n".join(lines) + "\n").encode("ascii")


def write_obj(mesh: trimesh.Trimesh, path: Path) -> str:
    """Write ``mesh`` to ``path`` as OBJ; returns the file's sha256 (hex)."""
    data = obj_bytes(mesh)
    path.write_bytes(data)
    return hashlib.sha256(data).hexdigest()


def mesh_sha256(mesh: trimesh.Trimesh) -> str:
    """The sha256 (hex) of the OBJ file that :func:`write_obj` would write for ``mesh``."""
    return hashlib.sha256(obj_bytes(mesh)).hexdigest()


def load_mesh(path: Path) -> trimesh.Trimesh:
    """Read one mesh file (OBJ or STL) as a single triangle mesh, vertices merged."""
    # trimesh types load() as Geometry; force="mesh" makes it a Trimesh.
    return cast(trimesh.Trimesh, trimesh.load(path, force="mesh", process=True))


def write_object_meshes(
    visual: trimesh.Trimesh, parts: list[trimesh.Trimesh], directory: Path
) -> tuple[str, list[str], str]:
    """Write ``visual.obj`` and ``collision_XX.obj`` into ``directory`` (created, stale
    collision files removed).

    Returns:
        The visual file name, the collision file names (both relative to ``directory``) and
        the visual file's sha256.
    """
    directory.mkdir(parents=True, exist_ok=True)
    for stale in directory.glob("collision_*.obj"):
        stale.unlink()
    sha = write_obj(visual, directory / "visual.obj")
    names = [f"collision_{i:02d}.obj" for i in range(len(parts))]
    for part, name in zip(parts, names, strict=True):
        write_obj(part, directory / name)
    return "visual.obj", names, sha
