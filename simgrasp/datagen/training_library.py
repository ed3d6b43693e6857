"""The training object library: instances of the training shape families, labelled and on disk.

:mod:`simgrasp.objects.generators.training_families` defines the families; this module deals
instances round-robin over them, draws each from its own seed, keeps a draw that fits the
workspace and has top-down grasps, and refuses a mesh whose sha256 equals a benchmark
object's (``visual_sha256`` of ``assets/objects``).

On disk (``<dir>/``): ``<instance>/visual.obj``, ``collision_XX.obj`` and
``grasp_candidates.npz`` (the object-frame antipodal candidates of
:func:`~simgrasp.groundtruth.grasp_labels.object_grasp_candidates`), and
``training_manifest.json`` listing, per instance, the ObjectAsset fields and ``family``,
``category``, ``seed``, ``params``, ``visual_sha256``.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from simgrasp.errors import UserError
from simgrasp.groundtruth.candidate_cache import load_candidates, save_candidates
from simgrasp.groundtruth.grasp_labels import (
    LabelConfig,
    ObjectGraspCandidates,
    object_grasp_candidates,
)
from simgrasp.objects.asset import ObjectAsset
from simgrasp.objects.decompose import limit_vertices
from simgrasp.objects.generators import BENCHMARK_SEED, GENERATORS
from simgrasp.objects.generators.training_families import TRAINING_FAMILIES, get_family
from simgrasp.objects.manifest import LIBRARY_DIR, asset_from_record, read_manifest
from simgrasp.objects.materials import get_material
from simgrasp.objects.meshfile import load_mesh, mesh_sha256, write_object_meshes
from simgrasp.objects.shapes import Solid

TRAINING_MANIFEST = "training_manifest.json"
CANDIDATES_FILE = "grasp_candidates.npz"
#: Bumped when the record layout or the way instances are drawn changes (3: the hinged tool,
#: rim container and flat tool families joined, so a library seed deals other instances).
TRAINING_MANIFEST_VERSION = 3
#: An instance must fit the workspace: largest footprint side and height [m].
MAX_FOOTPRINT_M = 0.22
MAX_HEIGHT_M = 0.15
#: An instance needs at least this many top-down graspable candidates (finger clearance).
MIN_CLEAR_CANDIDATES = 5
#: Draws per instance before giving up (a draw fails the checks above or cannot be built).
MAX_ATTEMPTS = 8


@dataclass(frozen=True)
class TrainingInstance:
    """One planned training object: ``name`` (``<family>_<index>``), family and base seed."""

    name: str
    family: str
    seed: int


def instance_seed(library_seed: int, family: str, index: int) -> int:
    """The base seed of instance ``index`` of ``family`` in a library seeded ``library_seed``;
    never the benchmark seed."""
    sequence = np.random.SeedSequence([int(library_seed), zlib.crc32(family.encode()), int(index)])
    seed = int(sequence.generate_state(1, dtype=np.uint32)[0])
    return seed if seed != BENCHMARK_SEED else seed + 1


def plan_library(library_seed: int, n_objects: int) -> tuple[TrainingInstance, ...]:
    """``n_objects`` instances dealt round-robin over :data:`TRAINING_FAMILIES`."""
    if n_objects < 1:
        raise UserError(f"the training library needs at least 1 object, got {n_objects}")
    families = list(TRAINING_FAMILIES)
    instances = []
    for k in range(n_objects):
        family, index = families[k % len(families)], k // len(families)
        seed = instance_seed(library_seed, family, index)
        instances.append(TrainingInstance(f"{family}_{index:03d}", family, seed))
    return tuple(instances)


def benchmark_sha256s(library_dir: Path = LIBRARY_DIR) -> frozenset[str]:
    """The ``visual_sha256`` of every benchmark object."""
    return frozenset(r["visual_sha256"] for r in read_manifest(library_dir))


def _params_record(params: Any) -> dict:
    return json.loads(json.dumps(dataclasses.asdict(params)))


def _draw_solid(instance: TrainingInstance, attempt: int) -> tuple[Any, Solid]:
    family = get_family(instance.family)
    rng = np.random.default_rng([instance.seed, attempt])
    params = family.draw_params(rng)
    return params, family.make(rng, params)


def _acceptable(solid: Solid, candidates: ObjectGraspCandidates) -> bool:
    lo, hi = solid.visual.bounds
    size = hi - lo
    return bool(
        solid.visual.is_watertight
        and max(size[0], size[1]) <= MAX_FOOTPRINT_M
        and size[2] <= MAX_HEIGHT_M
        and int(candidates.clear.sum()) >= MIN_CLEAR_CANDIDATES
    )


def build_instance(
    instance: TrainingInstance,
    out_dir: Path,
    forbidden_sha256: frozenset[str],
    labels: LabelConfig = LabelConfig(),
) -> dict:
    """Write one instance under ``out_dir/<name>/`` and return its manifest record.

    Draws ``params`` and the solid from ``(seed, attempt)`` for attempt 0, 1, ... until one
    fits the workspace, is watertight and has top-down grasps (:func:`_acceptable`).

    Raises:
        RuntimeError: the mesh's sha256 is a benchmark object's (in ``forbidden_sha256``),
            or no attempt succeeded.
    """
    family = get_family(instance.family)
    for attempt in range(MAX_ATTEMPTS):
        try:
            params, solid = _draw_solid(instance, attempt)
        except ValueError:  # a boolean or hull that the draw made degenerate
            continue
        parts = [limit_vertices(p) for p in solid.convex_parts]
        sha = mesh_sha256(solid.visual)
        if sha in forbidden_sha256:
            raise RuntimeError(f"{instance.name}: its mesh is a benchmark object's (sha {sha})")
        label_rng = np.random.default_rng([instance.seed, attempt, 1])
        candidates = object_grasp_candidates(solid.visual, label_rng, labels)
        if _acceptable(solid, candidates):
            break
    else:
        raise RuntimeError(f"{instance.name}: no acceptable shape in {MAX_ATTEMPTS} draws")

    # Write into a fresh folder and move it in place, so a folder that exists is complete.
    final = out_dir / instance.name
    staging = out_dir / f".{instance.name}.partial"
    shutil.rmtree(staging, ignore_errors=True)
    visual_name, collision_names, sha = write_object_meshes(solid.visual, parts, staging)
    save_candidates(candidates, staging / CANDIDATES_FILE)
    written = load_mesh(staging / visual_name)
    lo, hi = written.bounds
    record = {
        "name": instance.name,
        "family": instance.family,
        "category": family.category,
        "split": "training",
        "seed": instance.seed,
        "attempt": attempt,
        "params": _params_record(params),
        "mass_kg": round(float(family.density_kg_m3 * written.volume), 4),
        "material": family.material,
        "friction_range": list(get_material(family.material).friction_range),
        "size_m": [round(float(v), 6) for v in hi - lo],
        "rgba": list(family.rgba),
        "transparent": False,
        "visual_mesh": f"{instance.name}/{visual_name}",
        "collision_meshes": [f"{instance.name}/{n}" for n in collision_names],
        "grasp_candidates": f"{instance.name}/{CANDIDATES_FILE}",
        "n_clear_candidates": int(candidates.clear.sum()),
        "visual_sha256": sha,
    }
    (staging / "record.json").write_text(json.dumps(record, indent=2) + "\n")
    shutil.rmtree(final, ignore_errors=True)
    staging.rename(final)
    return record


def built_record(instance: TrainingInstance, out_dir: Path) -> dict | None:
    """The record of an instance already built under ``out_dir`` (None if it is not)."""
    path = out_dir / instance.name / "record.json"
    if not path.is_file():
        return None
    record = json.loads(path.read_text())
    return (
        record if record["seed"] == instance.seed and record["family"] == instance.family else None
    )


@dataclass(frozen=True)
class TrainingLibrary:
    """The built training objects: manifest records and their folder."""

    directory: Path
    records: tuple[dict, ...]

    def names(self) -> list[str]:
        return [r["name"] for r in self.records]

    def record(self, name: str) -> dict:
        for r in self.records:
            if r["name"] == name:
                return r
        raise UserError(f"no training object {name!r} in {self.directory}")

    def asset(self, name: str) -> ObjectAsset:
        """The ObjectAsset of instance ``name`` (``split = "training"``)."""
        record = dict(self.record(name))
        record["split"] = "custom"  # ObjectAsset knows familiar/unseen/custom
        return asset_from_record(record, self.directory)

    def candidates(self, name: str) -> ObjectGraspCandidates:
        return load_candidates(self.directory / self.record(name)["grasp_candidates"])


def write_training_manifest(records: list[dict], out_dir: Path) -> Path:
    path = out_dir / TRAINING_MANIFEST
    text = json.dumps({"version": TRAINING_MANIFEST_VERSION, "objects": records}, indent=2)
    path.write_text(text + "\n")
    return path


def read_training_library(out_dir: Path) -> TrainingLibrary:
    """The library of ``out_dir/training_manifest.json``."""
    path = out_dir / TRAINING_MANIFEST
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as error:
        raise UserError(f"cannot read the training manifest {path}: {error}") from None
    if data.get("version") != TRAINING_MANIFEST_VERSION:
        raise UserError(
            f"{path} has version {data.get('version')!r}, expected {TRAINING_MANIFEST_VERSION}; "
            "delete the objects folder to rebuild it"
        )
    return TrainingLibrary(out_dir, tuple(data["objects"]))


def check_isolation(records: list[dict], library_dir: Path = LIBRARY_DIR) -> None:
    """Raise RuntimeError if a record is a benchmark mesh or comes from an unseen generator."""
    forbidden = benchmark_sha256s(library_dir)
    unseen = {name for name, g in GENERATORS.items() if g.split == "unseen"}
    for r in records:
        if r["visual_sha256"] in forbidden:
            raise RuntimeError(f"training object {r['name']} is a benchmark mesh")
        if r["family"] in unseen or r["family"] not in TRAINING_FAMILIES:
            raise RuntimeError(f"training object {r['name']} comes from family {r['family']}")
    shas = [r["visual_sha256"] for r in records]
    if len(set(shas)) != len(shas):
        raise RuntimeError("two training objects have the same mesh")


def build_training_library(
    out_dir: Path,
    instances: tuple[TrainingInstance, ...],
    map_fn: Callable = map,
    progress: Callable[[int, int], None] | None = None,
) -> TrainingLibrary:
    """Build the instances not yet under ``out_dir`` (``map_fn``: ``map`` or a pool's
    ``imap``), check isolation and write the training manifest."""
    out_dir.mkdir(parents=True, exist_ok=True)
    records: dict[str, dict] = {}
    todo = []
    for instance in instances:
        record = built_record(instance, out_dir)
        if record is None:
            todo.append(instance)
        else:
            records[instance.name] = record
    for done, record in enumerate(map_fn(_build_one, [(i, out_dir) for i in todo]), start=1):
        records[record["name"]] = record
        if progress is not None:
            progress(done, len(todo))
    ordered = [records[i.name] for i in instances]
    check_isolation(ordered)
    write_training_manifest(ordered, out_dir)
    return TrainingLibrary(out_dir, tuple(ordered))


def _build_one(job: tuple[TrainingInstance, Path]) -> dict:
    instance, out_dir = job
    return build_instance(instance, out_dir, benchmark_sha256s())
