"""Users' own meshes (``--objects-dir``): checked, put in the object frame, decomposed and
cached like library objects.

Rules, in order, for each ``*.obj`` / ``*.stl`` file (case-insensitive) directly in the folder
(category ``custom``) or in one of its sub-folders (category = the sub-folder's name):

1. Units are metres; if the bounding-box diagonal exceeds :data:`MILLIMETRE_DIAGONAL_M` the
   file is taken to be in millimetres, scaled by 1/1000, and a warning says so.
2. The mesh must load, have finite vertices, be watertight, enclose at least
   :data:`MIN_VOLUME_M3`, be at least :data:`MIN_THICKNESS_M` thick and :data:`MIN_SIZE_M`
   long, else it is skipped with a warning that says which.
3. The mesh rests as given (z up) if that is one of its stable poses
   (:mod:`~simgrasp.objects.resting_poses`); otherwise, since it would topple and roll
   for seconds after it is put down, it is turned into its most likely stable pose and a
   warning says so. It is moved so its footprint is centred at the origin and its lowest
   vertex is at z = 0.
4. It must fit the gripper: the smaller side of its horizontal bounding box must not exceed
   ``max_opening_m``, else it is skipped with a warning.
5. Mass = :data:`DENSITY_KG_M3` x volume, clamped to [:data:`MIN_MASS_KG`,
   :data:`MAX_MASS_KG`]; material
   :data:`~simgrasp.objects.materials.DEFAULT_MATERIAL`; split ``custom``.
6. An optional :data:`PROPERTIES_FILE` in the folder gives meshes, by file stem, another
   ``material`` (one of :data:`~simgrasp.objects.materials.MATERIALS`) or
   ``"transparent": true`` (the depth sensor sees through it, as through the library's
   glass; it is drawn like the glass, see-through). A stem no mesh has, another key or a
   wrong value is refused.

Each kept mesh is decomposed with :func:`~simgrasp.objects.decompose.convex_decomposition`
and written to ``<cache_dir>/<sha256 of the file and settings>/`` (reused on the next run).
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import cast

import numpy as np
import trimesh

from simgrasp.errors import UserError
from simgrasp.objects.asset import ObjectAsset
from simgrasp.objects.decompose import convex_decomposition
from simgrasp.objects.isolated import DEFAULT_TIMEOUT_S, IsolatedStepError, run_isolated
from simgrasp.objects.materials import DEFAULT_MATERIAL, get_material
from simgrasp.objects.meshfile import load_mesh, write_object_meshes
from simgrasp.objects.resting_poses import mesh_resting_poses
from simgrasp.objects.shapes import Solid, to_object_frame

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
#: A bounding-box diagonal above this means the file is in millimetres [m].
MILLIMETRE_DIAGONAL_M = 2.0
#: Less enclosed volume than this is a sheet or a degenerate mesh, not a solid [m^3] (1 mm^3).
MIN_VOLUME_M3 = 1e-9
#: A mesh thinner than this along a bounding-box axis is a sheet, not a solid [m].
MIN_THICKNESS_M = 5e-4
#: A mesh whose largest side is shorter than this cannot be grasped by the 2 cm pads [m].
MIN_SIZE_M = 0.015
#: Changes whenever processing changes, so stale cache entries are not reused.
_PIPELINE_VERSION = "user-mesh-2"


def default_cache_dir() -> Path:
    """``$XDG_CACHE_HOME/simgrasp/objects``, or ``~/.cache/simgrasp/objects``."""
    root = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(root) / "simgrasp" / "objects"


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
        max_opening_m: the gripper's opening; a wider mesh is skipped [m].
        decompose_timeout_s: a convex decomposition that runs longer is stopped and its mesh
            skipped [s].
        decompose: the decomposition, run in a child process (a module-level function,
            ``decompose(mesh) -> list[Trimesh]``).
    """

    max_opening_m: float = 0.10
    decompose_timeout_s: float = DEFAULT_TIMEOUT_S
    decompose: Callable[[trimesh.Trimesh], list[trimesh.Trimesh]] = convex_decomposition


def load_objects_dir(
    path: Path | str,
    cache_dir: Path | None = None,
    preparation: MeshPreparation = MeshPreparation(),
    progress: Callable[[str], None] | None = None,
) -> tuple[list[ObjectAsset], list[str]]:
    """The usable meshes of a user's folder as objects, and one warning per skipped or
    rescaled mesh (see the module docstring for the rules).

    Each mesh not yet in the cache is decomposed in a child process (a crash or a timeout
    skips that mesh with a warning that says so); ``progress`` gets one line per such mesh.

    Raises:
        UserError: the folder is missing, unreadable, holds no meshes, or none is usable.
    """
    directory = Path(path).expanduser()
    cache = default_cache_dir() if cache_dir is None else Path(cache_dir)
    assets: list[ObjectAsset] = []
    warnings: list[str] = []
    files = find_mesh_files(directory)
    properties = read_mesh_properties(directory, {file.stem for file, _ in files})
    for number, (file, category) in enumerate(files, start=1):
        started = time.perf_counter()
        mesh_properties = properties.get(file.stem, MeshProperties())
        asset, notes, decomposed = _load_one(file, category, mesh_properties, preparation, cache)
        if decomposed and progress is not None:
            outcome = "skipped" if asset is None else f"{len(asset.collision_meshes)} convex parts"
            progress(
                f"mesh {number}/{len(files)} {file.name}: {outcome} "
                f"({time.perf_counter() - started:.1f} s)"
            )
        warnings += notes
        if asset is None:
            continue
        if any(a.name == asset.name for a in assets):
            warnings.append(f"{file}: skipped, another mesh is already named {asset.name!r}")
            continue
        assets.append(asset)
    if not assets:
        raise UserError(f"no usable mesh in {directory}: " + "; ".join(warnings))
    return assets, warnings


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


def _checked_mesh(file: Path, max_opening_m: float) -> tuple[trimesh.Trimesh | None, list[str]]:
    """The mesh of ``file`` in the object frame if it passes the rules (None if not), and
    its warnings."""
    notes: list[str] = []
    try:
        # trimesh types load() as Geometry; force="mesh" makes it a Trimesh.
        unprocessed = cast(trimesh.Trimesh, trimesh.load(file, force="mesh", process=False))
        mesh = load_mesh(file)
    except Exception as error:  # any loader failure (format, parse, IO) means "unreadable"
        # trimesh reports undecodable bytes as a missing text-encoding module: say what it is.
        detail = "damaged, or not OBJ/STL" if isinstance(error, ImportError) else str(error)
        return None, [f"{file}: skipped, cannot read it as a mesh ({detail})"]
    if len(unprocessed.vertices) == 0:  # parsed, but nothing in it (with an encoding module
        # installed, trimesh parses undecodable bytes as an empty text file)
        return None, [
            f"{file}: skipped, cannot read it as a mesh (no vertices: damaged, or not OBJ/STL)"
        ]
    if not np.all(np.isfinite(np.asarray(unprocessed.vertices))):
        return None, [f"{file}: skipped, it has NaN or infinite vertex coordinates"]
    if len(mesh.faces) == 0:
        return None, [f"{file}: skipped, it has no triangles"]
    if not mesh.is_watertight:
        return None, [
            f"{file}: skipped, the mesh is not watertight (it has holes or open edges); "
            "close it (e.g. trimesh.repair.fill_holes, or MeshLab) and try again"
        ]
    if np.linalg.norm(mesh.extents) > MILLIMETRE_DIAGONAL_M:
        mesh.apply_scale(0.001)
        notes.append(
            f"{file}: bounding box diagonal over {MILLIMETRE_DIAGONAL_M:g} m, "
            "assuming millimetres and scaling by 1/1000"
        )
    if mesh.volume < 0:
        mesh.invert()
    if mesh.volume < MIN_VOLUME_M3 or float(min(mesh.extents)) < MIN_THICKNESS_M:
        return None, notes + [
            f"{file}: skipped, it encloses no volume to simulate ({mesh.volume * 1e9:.2g} mm^3, "
            f"{min(mesh.extents) * 1000:.2g} mm thin: a sheet or a degenerate mesh); a solid "
            f"needs at least {MIN_THICKNESS_M * 1000:g} mm of thickness"
        ]
    if float(max(mesh.extents)) < MIN_SIZE_M:
        return None, notes + [
            f"{file}: skipped, too small to grasp: its largest side is "
            f"{max(mesh.extents) * 1000:.1f} mm, the least is {MIN_SIZE_M * 1000:.0f} mm "
            "(is it in metres?)"
        ]
    poses = mesh_resting_poses(mesh)
    if poses and not any(p.natural for p in poses):
        mesh.apply_transform(poses[0].T_rest_object)
        notes.append(
            f"{file}: it does not rest stably z up as given; turned onto its most likely "
            f"stable pose ({100 * poses[0].probability:.0f}% of random drops)"
        )
    mesh = to_object_frame(Solid(visual=mesh, convex_parts=())).visual
    width_m = float(min(mesh.extents[:2]))
    if width_m > max_opening_m:
        return None, notes + [
            f"{file}: skipped, too big for the gripper: its narrower horizontal side is "
            f"{width_m * 100:.1f} cm, the gripper opens {max_opening_m * 100:.1f} cm"
        ]
    return mesh, notes


def _load_one(
    file: Path,
    category: str,
    properties: MeshProperties,
    preparation: MeshPreparation,
    cache: Path,
) -> tuple[ObjectAsset | None, list[str], bool]:
    """One user mesh as an asset with ``properties`` (None if skipped), its warnings, and
    whether it was decomposed now (not found in the cache)."""
    mesh, notes = _checked_mesh(file, preparation.max_opening_m)
    if mesh is None:
        return None, notes, False
    key = hashlib.sha256(
        file.read_bytes() + f"{_PIPELINE_VERSION}:{mesh.extents.tolist()}".encode()
    )
    directory = cache / key.hexdigest()[:24]
    meta_path = directory / "meta.json"
    decomposed = not meta_path.is_file()
    if not decomposed:
        meta = json.loads(meta_path.read_text())
    else:
        try:
            parts = run_isolated(
                _decompose_arrays,
                (preparation.decompose, mesh.vertices, mesh.faces),
                preparation.decompose_timeout_s,
            )
        except IsolatedStepError as error:
            return None, notes + [f"{file}: skipped, its convex decomposition {error}"], True
        visual_name, collision_names, sha = write_object_meshes(mesh, parts, directory)
        mass = float(np.clip(DENSITY_KG_M3 * mesh.volume, MIN_MASS_KG, MAX_MASS_KG))
        meta = {
            "visual_mesh": visual_name,
            "collision_meshes": collision_names,
            "visual_sha256": sha,
            "mass_kg": mass,
            "size_m": [float(v) for v in mesh.extents],
        }
        meta_path.write_text(json.dumps(meta, indent=2) + "\n")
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
    )
    return asset, notes, decomposed


def _decompose_arrays(
    decompose: Callable[[trimesh.Trimesh], list[trimesh.Trimesh]],
    vertices: np.ndarray,
    faces: np.ndarray,
) -> list[trimesh.Trimesh]:
    """``decompose`` of the mesh ``(vertices, faces)``: what the child process runs."""
    return decompose(trimesh.Trimesh(vertices, faces, process=False))
