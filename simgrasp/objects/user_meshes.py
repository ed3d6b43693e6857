"""Users' own meshes (``--objects-dir``): checked, repaired, put in the object frame,
decomposed and cached like library objects.

Rules, in order, for each ``*.obj`` / ``*.stl`` file (case-insensitive) directly in the folder
(category ``custom``) or in one of its sub-folders (category = the sub-folder's name):

1. Units are metres; if the bounding-box diagonal exceeds
   :data:`~simgrasp.objects.mesh_checks.MILLIMETRE_DIAGONAL_M` the file is taken to be in
   millimetres, scaled by 1/1000, and a warning says so.
2. The mesh must load, have finite vertices and at most
   :data:`~simgrasp.objects.mesh_checks.MAX_FACES` triangles. Duplicate vertices are merged,
   disconnected specks removed, inverted normals turned outward and holes closed
   (:mod:`~simgrasp.objects.repair`; a warning lists the repairs and the volume change); a
   mesh whose repair would be large is refused with the reason. It must then enclose at
   least :data:`~simgrasp.objects.mesh_checks.MIN_VOLUME_M3`, be at least
   :data:`~simgrasp.objects.mesh_checks.MIN_THICKNESS_M` thick and
   :data:`~simgrasp.objects.mesh_checks.MIN_SIZE_M` long.
3. The mesh rests as given (z up) if that is one of its stable poses
   (:mod:`~simgrasp.objects.resting_poses`); otherwise, since it would topple and roll
   for seconds after it is put down, it is turned into its most likely stable pose and a
   warning says so. It is moved so its footprint is centred at the origin and its lowest
   vertex is at z = 0.
4. It must fit the gripper: the smaller side of its horizontal bounding box must not exceed
   ``max_opening_m``, else it is refused, with the scale factor that would make it fit.
5. Its collision parts come from the first step of a decomposition chain that succeeds
   (:mod:`~simgrasp.objects.decomposition_chain`: CoACD, CoACD preprocessed, V-HACD, the
   convex hull); a convex mesh is its own hull. A fallback is a warning; the method, part
   count and time are in :attr:`ObjectAsset.collision` (and so in ``run.json`` and rows).
6. Mass = :data:`DENSITY_KG_M3` x volume, clamped to [:data:`MIN_MASS_KG`,
   :data:`MAX_MASS_KG`]; material
   :data:`~simgrasp.objects.materials.DEFAULT_MATERIAL`; split ``custom``.
7. An optional :data:`PROPERTIES_FILE` in the folder gives meshes, by file stem, another
   ``material`` (one of :data:`~simgrasp.objects.materials.MATERIALS`) or
   ``"transparent": true`` (the depth sensor sees through it, as through the library's
   glass; it is drawn like the glass, see-through). A stem no mesh has, another key or a
   wrong value is refused.

Rules 1-5 run in child processes under one CPU-time limit and one memory limit per mesh
(:class:`MeshPreparation`), so a crash, a hang or a huge scan costs one mesh, not the run.
Each outcome, a refusal included, is cached by the file's bytes, the settings and the code
(:mod:`~simgrasp.objects.preparation_cache`): the next run with the same folder prepares
nothing, and a mesh that failed is not tried again.
"""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from simgrasp.errors import UserError
from simgrasp.objects.asset import CollisionSource, ObjectAsset
from simgrasp.objects.decompose import HullSettings, hull_parts
from simgrasp.objects.decomposition_chain import (
    DEFAULT_CHAIN,
    HULL_METHOD,
    Decomposition,
    DecompositionFailed,
    DecompositionStep,
    decompose_with_fallback,
    wall_limit_s,
)
from simgrasp.objects.isolated import (
    DEFAULT_TIMEOUT_S,
    IsolatedStepError,
    children_cpu_s,
    run_isolated,
)
from simgrasp.objects.materials import DEFAULT_MATERIAL, get_material
from simgrasp.objects.mesh_checks import MAX_FACES, CheckedMesh, CheckSettings, check_mesh_file
from simgrasp.objects.meshfile import write_object_meshes
from simgrasp.objects.preparation_cache import (
    cache_root,
    preparation_key,
    read_entry,
    write_entry,
)
from simgrasp.objects.repair import RepairLimits

MESH_SUFFIXES = (".obj", ".stl")
#: The optional file of per-mesh properties in a user's folder (rule 6).
PROPERTIES_FILE = "objects.json"
#: How a mesh is drawn: opaque grey, or see-through like the library's glass.
OPAQUE_RGBA = (0.6, 0.6, 0.6, 1.0)
TRANSPARENT_RGBA = (0.85, 0.92, 0.95, 0.3)
#: The category of meshes lying directly in the folder.
ROOT_CATEGORY = "custom"
DENSITY_KG_M3 = 500.0
MIN_MASS_KG, MAX_MASS_KG = 0.02, 1.0
#: The default address-space limit of each child process that prepares a mesh [bytes].
DEFAULT_MEMORY_LIMIT_BYTES = 4 * 2**30
#: The collision geometry of a convex mesh: its hull, one part.
CONVEX_CHAIN = (DecompositionStep("convex", hull_parts, HullSettings(), max_s=DEFAULT_TIMEOUT_S),)


def find_mesh_files(directory: Path) -> list[tuple[Path, str]]:
    """``(file, category)`` for every mesh in ``directory`` and its immediate sub-folders.

    Raises:
        UserError: the folder is missing, unreadable, or holds no mesh files.
    """
    if not directory.is_dir():
        raise UserError(f"objects folder {directory} does not exist or is not a folder")
    try:
        entries = sorted(directory.iterdir())
        found = [(p, ROOT_CATEGORY) for p in entries if _is_mesh(p)]
        for sub in (p for p in entries if p.is_dir()):
            found += [(p, sub.name) for p in sorted(sub.iterdir()) if _is_mesh(p)]
    except OSError as error:
        raise UserError(f"cannot read objects folder {directory}: {error}") from None
    if not found:
        raise UserError(
            f"objects folder {directory} holds no meshes: put {' or '.join(MESH_SUFFIXES)} "
            "files in it (a sub-folder's name becomes their category)"
        )
    return found


@dataclass(frozen=True)
class MeshPreparation:
    """How users' meshes are turned into objects.

    Attributes:
        max_opening_m: the gripper's opening; a wider mesh is refused [m].
        decompose_timeout_s: the CPU-time limit of one mesh's whole preparation (reading,
            repair, stable poses and every decomposition step but the last resort, all
            child processes together); a mesh that needs more is refused or falls back [s].
        memory_limit_bytes: the address-space limit of each child process that prepares a
            mesh [bytes].
        max_faces: a mesh with more triangles is refused at once.
        repair: how large a repair may be.
        chain: the decomposition steps, tried in order (:mod:`.decomposition_chain`).
    """

    max_opening_m: float = 0.10
    decompose_timeout_s: float = DEFAULT_TIMEOUT_S
    memory_limit_bytes: int = DEFAULT_MEMORY_LIMIT_BYTES
    max_faces: int = MAX_FACES
    repair: RepairLimits = RepairLimits()
    chain: tuple[DecompositionStep, ...] = DEFAULT_CHAIN

    @property
    def checks(self) -> CheckSettings:
        """The settings of :func:`~simgrasp.objects.mesh_checks.check_mesh_file`."""
        return CheckSettings(self.max_opening_m, self.max_faces, self.repair)

    def key(self) -> dict[str, Any]:
        """What of these settings a preparation depends on, JSON-ready (cache key)."""
        return {
            "checks": asdict(self.checks),
            "time_limit_s": self.decompose_timeout_s,
            "memory_limit_bytes": self.memory_limit_bytes,
            "chain": [step.key() for step in self.chain],
        }


def load_objects_dir(
    path: Path | str,
    cache_dir: Path | None = None,
    preparation: MeshPreparation = MeshPreparation(),
    progress: Callable[[str], None] | None = None,
) -> tuple[list[ObjectAsset], list[str]]:
    """The usable meshes of a user's folder as objects, and one warning per refused,
    repaired, turned, rescaled or fallen-back mesh (see the module docstring for the rules).

    Each mesh not yet in the cache (``cache_dir``, else
    :func:`~simgrasp.objects.preparation_cache.cache_root`'s default) is prepared in child
    processes; ``progress`` gets one line per such mesh, and one for the folder.

    Raises:
        UserError: the folder is missing, unreadable, holds no meshes, or none is usable.
    """
    directory = Path(path).expanduser()
    cache = cache_root(cache_dir)
    assets: list[ObjectAsset] = []
    warnings: list[str] = []
    files = find_mesh_files(directory)
    properties = read_mesh_properties(directory, {file.stem for file, _ in files})
    folder_started = time.perf_counter()
    prepared = 0
    for number, (file, category) in enumerate(files, start=1):
        started = time.perf_counter()
        mesh_properties = properties.get(file.stem, MeshProperties())
        asset, notes, cached = _load_one(file, category, mesh_properties, preparation, cache)
        if not cached:
            prepared += 1
            if progress is not None:
                progress(
                    f"mesh {number}/{len(files)} {file.name}: {_outcome(asset)} "
                    f"({time.perf_counter() - started:.1f} s)"
                )
        warnings += notes
        if asset is None:
            continue
        if any(a.name == asset.name for a in assets):
            warnings.append(f"{file}: skipped, another mesh is already named {asset.name!r}")
            continue
        assets.append(asset)
    if progress is not None:
        progress(
            f"{len(files)} meshes ({len(files) - prepared} from the cache in {cache}): "
            f"{len(assets)} accepted in {time.perf_counter() - folder_started:.1f} s"
        )
    if not assets:
        raise UserError(f"no usable mesh in {directory}: " + "; ".join(warnings))
    return assets, warnings


def _outcome(asset: ObjectAsset | None) -> str:
    if asset is None or asset.collision is None:
        return "skipped"
    return f"{asset.collision.parts} convex parts ({asset.collision.method})"


@dataclass(frozen=True)
class MeshProperties:
    """What :data:`PROPERTIES_FILE` says of one mesh (rule 6).

    Attributes:
        material: its material's name.
        transparent: the depth sensor sees through it.
    """

    material: str = DEFAULT_MATERIAL
    transparent: bool = False

    @property
    def rgba(self) -> tuple[float, float, float, float]:
        """How the mesh is drawn: see-through if transparent, else opaque grey."""
        return TRANSPARENT_RGBA if self.transparent else OPAQUE_RGBA


def read_mesh_properties(directory: Path, stems: set[str]) -> dict[str, MeshProperties]:
    """The properties of ``directory``'s :data:`PROPERTIES_FILE` by mesh stem (none if the
    file is absent).

    Raises:
        UserError: the file is not a JSON object of objects, names a stem not in ``stems``,
            or holds another key, an unknown material or a non-boolean ``transparent``.
    """
    path = directory / PROPERTIES_FILE
    if not path.is_file():
        return {}
    try:
        records = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise UserError(f"{path}: not readable as JSON ({error})") from None
    if not isinstance(records, dict) or not all(isinstance(r, dict) for r in records.values()):
        raise UserError(f'{path}: must map mesh names to objects, e.g. {{"bottle": {{...}}}}')
    properties = {}
    for stem, record in records.items():
        where = f"{path}: {stem!r}"
        if stem not in stems:
            raise UserError(f"{where}: no mesh of that name; meshes: {', '.join(sorted(stems))}")
        unknown = set(record) - {"material", "transparent"}
        if unknown:
            raise UserError(
                f"{where}: unknown key {sorted(unknown)[0]!r}; keys: material, transparent"
            )
        material = record.get("material", DEFAULT_MATERIAL)
        if not isinstance(material, str):
            raise UserError(f"{where}: material must be a name")
        get_material(material)  # a UserError lists the valid names
        transparent = record.get("transparent", False)
        if not isinstance(transparent, bool):
            raise UserError(f"{where}: transparent must be true or false")
        properties[stem] = MeshProperties(material, transparent)
    return properties


def _is_mesh(path: Path) -> bool:
    return path.is_file() and path.suffix.lower() in MESH_SUFFIXES


def _load_one(
    file: Path,
    category: str,
    properties: MeshProperties,
    preparation: MeshPreparation,
    cache: Path,
) -> tuple[ObjectAsset | None, list[str], bool]:
    """One user mesh as an asset with ``properties`` (None if refused), its warnings, and
    whether its preparation came from the cache."""
    try:
        data = file.read_bytes()
    except OSError as error:
        return None, [f"{file}: skipped, cannot read it ({error.strerror or error})"], False
    key = preparation_key(data, preparation.key(), extra_sources=(sys.modules[__name__],))
    directory = cache / key[:24]
    meta = read_entry(directory)
    cached = meta is not None
    if meta is None:
        meta = _prepare(file, preparation, directory)
        write_entry(directory, meta)
    notes = [f"{file}: {note}" for note in meta["notes"]]
    if meta["status"] == "refused":
        again = f" (cached: delete {directory} to try again)" if cached else ""
        return None, notes + [f"{file}: skipped, {meta['reason']}{again}"], cached
    asset = ObjectAsset(
        name=file.stem,
        category=category,
        split="custom",
        mass_kg=meta["mass_kg"],
        material=properties.material,
        visual_mesh=directory / meta["visual_mesh"],
        collision_meshes=tuple(directory / n for n in meta["collision_meshes"]),
        size_m=tuple(meta["size_m"]),
        rgba=properties.rgba,
        transparent=properties.transparent,
        collision=CollisionSource(**meta["collision"]),
    )
    return asset, notes, cached


def _prepare(file: Path, preparation: MeshPreparation, directory: Path) -> dict[str, Any]:
    """Check, repair and decompose ``file`` in child processes under the preparation's time
    and memory limits; the outcome as a cache entry (mesh files written to ``directory``)."""
    started, used_before_s = time.monotonic(), children_cpu_s()
    limit_s = preparation.decompose_timeout_s
    try:
        checked: CheckedMesh = run_isolated(
            check_mesh_file,
            (file, preparation.checks),
            wall_limit_s(limit_s),
            preparation.memory_limit_bytes,
            cpu_limit_s=limit_s,
        )
    except IsolatedStepError as error:
        reason = f"reading, repairing and finding its stable poses {error}"
        return _refusal(reason, [], started)
    if checked.refusal is not None:
        return _refusal(checked.refusal, list(checked.notes), started)
    mesh = checked.mesh
    chain = CONVEX_CHAIN if checked.convex else preparation.chain
    try:
        left_s = limit_s - (children_cpu_s() - used_before_s)
        decomposition = decompose_with_fallback(mesh, chain, left_s, preparation.memory_limit_bytes)
    except DecompositionFailed as error:
        reason = f"its convex decomposition failed with every method ({error})"
        return _refusal(reason, list(checked.notes), started)
    visual_name, collision_names, sha = write_object_meshes(mesh, decomposition.parts, directory)
    return {
        "status": "accepted",
        "notes": [*checked.notes, *_fallback_notes(decomposition)],
        "visual_mesh": visual_name,
        "collision_meshes": collision_names,
        "visual_sha256": sha,
        "mass_kg": float(np.clip(DENSITY_KG_M3 * mesh.volume, MIN_MASS_KG, MAX_MASS_KG)),
        "size_m": [float(v) for v in mesh.extents],
        "collision": CollisionSource(
            decomposition.method, len(decomposition.parts), decomposition.seconds
        ).as_dict(),
        "preparation_s": round(time.monotonic() - started, 2),
    }


def _fallback_notes(decomposition: Decomposition) -> list[str]:
    """The warnings of a decomposition that did not come from the chain's first step."""
    notes = []
    if decomposition.failures:
        notes.append(
            f"convex decomposition: {'; '.join(decomposition.failures)}; "
            f"used {decomposition.method} ({len(decomposition.parts)} parts)"
        )
    if decomposition.method == HULL_METHOD:
        notes.append(
            "its collision shape is its convex hull: contact on its concave parts is "
            "approximate (the hull fills them in)"
        )
    return notes


def _refusal(reason: str, notes: list[str], started: float) -> dict[str, Any]:
    return {
        "status": "refused",
        "reason": reason,
        "notes": notes,
        "preparation_s": round(time.monotonic() - started, 2),
    }
