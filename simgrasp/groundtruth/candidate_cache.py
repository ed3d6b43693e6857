"""A disk cache of objects' ground-truth grasp candidates (seconds of ray casts per object).

:func:`cached_object_grasp_candidates` returns what
:func:`simgrasp.groundtruth.grasp_labels.object_grasp_candidates` would compute for a mesh file,
from ``<cache dir>/grasp_candidates/<key>.npz`` when that exists. The key is a SHA-256 of
everything the result depends on: the mesh file's bytes, the RNG seed, the
:class:`~simgrasp.groundtruth.grasp_labels.LabelConfig`, the source of the modules that compute the
candidates, and the numpy and trimesh versions. A change to any of them is a new key, so a
stale entry is never read; an unreadable entry is recomputed and rewritten.

The cache directory is ``$SIMGRASP_CACHE_DIR``, else ``$XDG_CACHE_HOME/simgrasp``, else
``~/.cache/simgrasp``; ``SIMGRASP_CACHE_DIR=off`` turns caching off. Entries are written to a
temporary file and renamed, so concurrent runs never read half a file.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import tempfile
import time
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import cast

import numpy as np
import trimesh

from simgrasp.groundtruth import antipodal, grasp_labels, plate_grasps
from simgrasp.groundtruth.grasp_labels import (
    LabelConfig,
    ObjectGraspCandidates,
    object_grasp_candidates,
)

CACHE_ENV = "SIMGRASP_CACHE_DIR"
CACHE_OFF = "off"
#: Modules whose code decides the candidates: editing one invalidates every entry.
_SOURCES = (antipodal, grasp_labels, plate_grasps)


def default_cache_dir() -> Path | None:
    """The cache directory from the environment (module docstring), None when turned off."""
    configured = os.environ.get(CACHE_ENV)
    if configured is not None:
        return None if configured.strip().lower() in ("", CACHE_OFF) else Path(configured)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "simgrasp"


def save_candidates(candidates: ObjectGraspCandidates, path: Path) -> None:
    """Write grasp candidates as ``.npz`` (inverse of :func:`load_candidates`)."""
    with Path(path).open("wb") as f:
        np.savez(f, **dataclasses.asdict(candidates))


def load_candidates(path: Path) -> ObjectGraspCandidates:
    """Grasp candidates written by :func:`save_candidates`."""
    with np.load(path) as data:
        return ObjectGraspCandidates(**{k: data[k] for k in data.files})


def candidates_key(mesh_path: Path, seed: int, config: LabelConfig) -> str:
    """The SHA-256 (hex) naming the cache entry of these inputs."""
    digest = hashlib.sha256()
    digest.update(Path(mesh_path).read_bytes())
    settings = {
        "seed": int(seed),
        "labels": dataclasses.asdict(config),
        "numpy": np.__version__,
        "trimesh": trimesh.__version__,
    }
    digest.update(json.dumps(settings, sort_keys=True).encode())
    for module in _SOURCES:
        assert module.__file__ is not None  # modules of this package, loaded from files
        digest.update(Path(module.__file__).read_bytes())
    return digest.hexdigest()


def cached_object_grasp_candidates(
    mesh_path: Path,
    seed: int,
    config: LabelConfig = LabelConfig(),
    cache_dir: Path | None = None,
    announce: Callable[[str], None] | None = None,
) -> ObjectGraspCandidates:
    """The object-frame candidates of the mesh at ``mesh_path``, sampled with
    ``numpy.random.default_rng(seed)``; read from and written to ``cache_dir`` (None: no
    cache). ``announce`` gets a line before and after a computation (not for a cache hit):
    it takes seconds, once per mesh."""
    entry = None
    if cache_dir is not None:
        key = candidates_key(mesh_path, seed, config)
        entry = Path(cache_dir) / "grasp_candidates" / f"{key}.npz"
        if entry.is_file():
            try:
                return load_candidates(entry)
            except (OSError, ValueError, KeyError, TypeError, zipfile.BadZipFile):
                pass  # damaged: recompute and overwrite below
    where = f"cached in {cache_dir}" if cache_dir is not None else "not cached"
    if announce is not None:
        announce(f"ground truth of {Path(mesh_path).name}: computing once ({where})")
    started = time.perf_counter()
    # trimesh types load() as Geometry; force="mesh" makes it a Trimesh.
    mesh = cast(trimesh.Trimesh, trimesh.load(str(mesh_path), force="mesh"))
    candidates = object_grasp_candidates(mesh, np.random.default_rng(seed), config)
    if entry is not None:
        _write_atomically(candidates, entry)
    if announce is not None:
        announce(
            f"ground truth of {Path(mesh_path).name}: {len(candidates.centre)} candidates in "
            f"{time.perf_counter() - started:.1f} s (not counted in the trials' times)"
        )
    return candidates


def _write_atomically(candidates: ObjectGraspCandidates, entry: Path) -> None:
    temporary: Path | None = None
    try:
        entry.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=entry.parent, suffix=".tmp", delete=False) as f:
            temporary = Path(f.name)
        save_candidates(candidates, temporary)
        temporary.replace(entry)
    except OSError:  # a read-only or full disk only costs the next run the computation
        if temporary is not None:
            temporary.unlink(missing_ok=True)
