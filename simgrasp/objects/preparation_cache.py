"""A disk cache of users' mesh preparations, refusals included: a folder is paid for once.

Preparing a mesh (checks, repair, stable poses, a decomposition chain) takes seconds to
minutes, and a mesh that crashed or timed out would do so again. Each outcome is kept in
``<cache root>/<key>/meta.json`` (with the object's mesh files beside it when accepted),
where the key is a SHA-256 of everything the outcome depends on: the file's bytes, the
preparation settings, the source of the modules that prepare it and the versions of the
packages they call (:func:`preparation_key`). A change to any of them is a new key, so a
stale entry is never read; a damaged entry is prepared again.

The cache root is ``objects/`` in the cache directory of
:func:`simgrasp.groundtruth.candidate_cache.default_cache_dir` (``$SIMGRASP_CACHE_DIR``, else
``$XDG_CACHE_HOME/simgrasp``, else ``~/.cache/simgrasp``); with ``SIMGRASP_CACHE_DIR=off``
each run prepares into a fresh temporary folder. ``meta.json`` is written last, by rename,
so an interrupted preparation leaves no entry.
"""

from __future__ import annotations

import hashlib
import json
import tempfile
from importlib import metadata
from pathlib import Path
from types import ModuleType
from typing import Any

from simgrasp.groundtruth.candidate_cache import default_cache_dir
from simgrasp.objects import decompose, decomposition_chain, mesh_checks, meshfile, repair
from simgrasp.objects import resting_poses as resting_poses_module
from simgrasp.objects.shapes import solid

META_FILE = "meta.json"
#: Modules whose code decides a preparation: editing one invalidates every entry.
_SOURCES: tuple[ModuleType, ...] = (
    decompose, decomposition_chain, mesh_checks, meshfile, repair, resting_poses_module, solid,
)  # fmt: skip
#: Packages whose version can change a preparation's outcome.
_PACKAGES = ("numpy", "trimesh", "coacd", "vhacdx", "pymeshfix", "scipy")


def cache_root(cache_dir: Path | None) -> Path:
    """Where preparations are kept: ``cache_dir`` if given, else the default (module
    docstring), else (caching turned off) a fresh temporary folder."""
    if cache_dir is not None:
        return Path(cache_dir)
    base = default_cache_dir()
    if base is None:
        return Path(tempfile.mkdtemp(prefix="simgrasp-objects-"))
    return base / "objects"


def preparation_key(mesh_bytes: bytes, settings: dict[str, Any], extra_sources: tuple = ()) -> str:
    """The SHA-256 (hex) naming the entry of a mesh file's bytes prepared with ``settings``
    (JSON-ready) by this code (``extra_sources``: more modules whose code counts)."""
    digest = hashlib.sha256(mesh_bytes)
    versions = {name: _version(name) for name in _PACKAGES}
    digest.update(json.dumps({"settings": settings, "packages": versions}, sort_keys=True).encode())
    for module in (*_SOURCES, *extra_sources):
        if module.__file__ is not None:
            digest.update(Path(module.__file__).read_bytes())
    return digest.hexdigest()


def read_entry(directory: Path) -> dict[str, Any] | None:
    """The recorded outcome in ``directory``; None if there is none, it is damaged, or an
    accepted mesh's files are missing."""
    try:
        meta = json.loads((directory / META_FILE).read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return None
    if not isinstance(meta, dict) or meta.get("status") not in ("accepted", "refused"):
        return None
    if meta["status"] == "accepted":
        files = [meta.get("visual_mesh"), *meta.get("collision_meshes", [])]
        if not all(isinstance(f, str) and (directory / f).is_file() for f in files):
            return None
    return meta


def write_entry(directory: Path, meta: dict[str, Any]) -> None:
    """Record ``meta`` in ``directory`` (created) by an atomic rename; a read-only or full
    disk only costs the next run the preparation."""
    try:
        directory.mkdir(parents=True, exist_ok=True)
        temporary = directory / f"{META_FILE}.tmp"
        temporary.write_text(json.dumps(meta, indent=2) + "\n")
        temporary.replace(directory / META_FILE)
    except OSError:
        pass


def _version(package: str) -> str | None:
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return None
