"""The library manifest: ``assets/objects/manifest.json``, one record per object.

Each record holds the :class:`~simgrasp.objects.asset.ObjectAsset` fields (mesh paths
relative to the manifest's folder) plus how the object was made (``generator``, ``seed``,
``params``) and ``visual_sha256``, the sha256 of its ``visual.obj``. The top-level
``materials`` table gives each material's friction range (:mod:`~simgrasp.objects.materials`).
"""

from __future__ import annotations

import json
from pathlib import Path

from simgrasp.errors import UserError
from simgrasp.objects.asset import ObjectAsset
from simgrasp.objects.materials import MATERIALS
from simgrasp.resources import shipped_dir

#: The library's asset folder, found from this file (the repository's ``assets/objects``).
LIBRARY_DIR = shipped_dir("assets") / "objects"
MANIFEST_NAME = "manifest.json"
#: Bumped when the record layout changes.
MANIFEST_VERSION = 2


def read_manifest(directory: Path = LIBRARY_DIR) -> list[dict]:
    """The records of ``directory/manifest.json``, in library order."""
    path = directory / MANIFEST_NAME
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as error:
        raise UserError(
            f"cannot read the object manifest {path}: {error}; "
            "regenerate it with `python -m simgrasp.objects.build`"
        ) from None
    if data.get("version") != MANIFEST_VERSION:
        raise UserError(
            f"object manifest {path} has version {data.get('version')!r}, expected "
            f"{MANIFEST_VERSION}; regenerate it with `python -m simgrasp.objects.build`"
        )
    return data["objects"]


def write_manifest(records: list[dict], directory: Path) -> Path:
    """Write ``records`` as ``directory/manifest.json`` (stable key order, 2-space indent)."""
    path = directory / MANIFEST_NAME
    materials = {m.name: list(m.friction_range) for m in MATERIALS.values()}
    text = json.dumps(
        {"version": MANIFEST_VERSION, "materials": materials, "objects": records}, indent=2
    )
    path.write_text(text + "\n")
    return path


def asset_from_record(record: dict, directory: Path) -> ObjectAsset:
    """The :class:`ObjectAsset` a manifest record describes, paths resolved under
    ``directory``."""
    return ObjectAsset(
        name=record["name"],
        category=record["category"],
        split=record["split"],
        mass_kg=float(record["mass_kg"]),
        material=str(record["material"]),
        visual_mesh=directory / record["visual_mesh"],
        collision_meshes=tuple(directory / p for p in record["collision_meshes"]),
        size_m=_floats3(record["size_m"]),
        rgba=_floats4(record["rgba"]),
        transparent=bool(record["transparent"]),
    )


def _floats3(values: list) -> tuple[float, float, float]:
    x, y, z = (float(v) for v in values)
    return x, y, z


def _floats4(values: list) -> tuple[float, float, float, float]:
    r, g, b, a = (float(v) for v in values)
    return r, g, b, a


def record_from_asset(asset: ObjectAsset, directory: Path, **provenance) -> dict:
    """The manifest record of ``asset`` (paths relative to ``directory``) plus
    ``provenance`` entries."""
    return {
        "name": asset.name,
        "category": asset.category,
        "split": asset.split,
        "mass_kg": round(asset.mass_kg, 4),
        "material": asset.material,
        "friction_range": list(asset.friction_range),
        "size_m": [round(v, 6) for v in asset.size_m],
        "rgba": list(asset.rgba),
        "transparent": asset.transparent,
        "visual_mesh": asset.visual_mesh.relative_to(directory).as_posix(),
        "collision_meshes": [p.relative_to(directory).as_posix() for p in asset.collision_meshes],
        **provenance,
    }
