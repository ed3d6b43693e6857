"""The training object library: procedural instances that are never benchmark objects.

Like Cornell's 240 household objects, the simulated dataset shows many *instances* of object
families, not the benchmark's 24 objects themselves:

- every **familiar** generator of :data:`~simgrasp.sim.objects.generators.GENERATORS`
  (banana, apple, ..., spoon), drawn with a seed other than the benchmark's and with params
  that differ from its defaults: every length scaled by one factor drawn from
  ``LENGTH_SCALE_RANGE`` (the object's size, kept within the gripper) and the generator's
  own per-size ``spread`` widened by ``SPREAD_FACTOR``;
- **generic** shapes (:data:`GENERIC_FAMILIES`): boxes, prisms and cylinders, random convex
  blobs, non-convex blobs made of two to four boxes and capsules, and (from
  :mod:`simgrasp.datagen.training_shapes`) hinged two-handled tools (plier-, scissor- and
  clamp-like), thin-walled open containers (bowls, pans, trays, lidless boxes) and flat
  tools (spatulas, knives, rulers, keys).

No generator of an *unseen* object is ever used, and :func:`build_instance` refuses a mesh
whose sha256 equals a benchmark object's (``visual_sha256`` of ``assets/objects``).

On disk (``<dir>/``): ``<instance>/visual.obj``, ``collision_XX.obj`` and
``grasp_candidates.npz`` (the object-frame antipodal candidates of
:func:`~simgrasp.sim.grasp_labels.object_grasp_candidates`), and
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
import trimesh

from simgrasp.datagen.training_shapes import (
    draw_flat_tool,
    draw_hinged_tool,
    draw_rim_container,
    make_flat_tool,
    make_hinged_tool,
    make_rim_container,
)
from simgrasp.errors import UserError
from simgrasp.registry import Registry
from simgrasp.sim.candidate_cache import load_candidates, save_candidates
from simgrasp.sim.grasp_labels import LabelConfig, ObjectGraspCandidates, object_grasp_candidates
from simgrasp.sim.objects.asset import ObjectAsset
from simgrasp.sim.objects.decompose import limit_vertices
from simgrasp.sim.objects.generators import BENCHMARK_SEED, GENERATORS
from simgrasp.sim.objects.manifest import LIBRARY_DIR, asset_from_record, read_manifest
from simgrasp.sim.objects.materials import get_material
from simgrasp.sim.objects.meshfile import load_mesh, mesh_sha256, write_object_meshes
from simgrasp.sim.objects.shapes import (
    Solid,
    box_solid,
    convex_solid,
    rest_stably,
    revolve,
    to_object_frame,
    union,
)

TRAINING_MANIFEST = "training_manifest.json"
CANDIDATES_FILE = "grasp_candidates.npz"
#: Bumped when the record layout or the way instances are drawn changes (3: the hinged tool,
#: rim container and flat tool families joined, so a library seed deals other instances).
TRAINING_MANIFEST_VERSION = 3
#: Category of the generic shapes (the benchmark's categories name the familiar families).
GENERIC_CATEGORY = "generic"

#: Familiar instances: every length of the default params times a factor from this range.
LENGTH_SCALE_RANGE = (0.85, 1.15)
#: Familiar instances: the generator's per-size random spread times this.
SPREAD_FACTOR = 1.5
#: An instance must fit the workspace: largest footprint side and height [m].
MAX_FOOTPRINT_M = 0.22
MAX_HEIGHT_M = 0.15
#: An instance needs at least this many top-down graspable candidates (finger clearance).
MIN_CLEAR_CANDIDATES = 5
#: Draws per instance before giving up (a draw fails the checks above or cannot be built).
MAX_ATTEMPTS = 8


@dataclass(frozen=True)
class TrainingFamily:
    """A family of training shapes.

    Attributes:
        name: the family, e.g. ``"banana"`` (a familiar generator) or ``"generic_box"``.
        category: a benchmark category for familiar families, :data:`GENERIC_CATEGORY` else.
        draw_params: ``draw_params(rng) -> params`` (a frozen dataclass) of one instance.
        make: ``make(rng, params) -> Solid`` in the ObjectAsset object frame (z up, resting).
        density_kg_m3: mass = density x visual volume [kg/m^3].
        material: the surface material (sets the friction range).
        rgba: base colour (the dataset recolours every image).
    """

    name: str
    category: str
    draw_params: Callable[[np.random.Generator], Any]
    make: Callable[[np.random.Generator, Any], Solid]
    density_kg_m3: float
    material: str
    rgba: tuple[float, float, float, float]


def scaled_params(params: Any, length_scale: float, spread_factor: float) -> Any:
    """``params`` with every length field (``*_m``: a float or a tuple of floats) times
    ``length_scale`` and ``spread`` times ``spread_factor``; other fields unchanged."""
    changes: dict[str, Any] = {}
    for field in dataclasses.fields(params):
        value = getattr(params, field.name)
        if field.name.endswith("_m") and isinstance(value, float):
            changes[field.name] = value * length_scale
        elif field.name.endswith("_m") and isinstance(value, tuple):
            changes[field.name] = tuple(v * length_scale for v in value)
        elif field.name == "spread":
            changes[field.name] = value * spread_factor
    return dataclasses.replace(params, **changes)


def _familiar_family(name: str) -> TrainingFamily:
    generator = GENERATORS[name]

    def draw_params(rng: np.random.Generator) -> Any:
        scale = float(rng.uniform(*LENGTH_SCALE_RANGE))
        return scaled_params(generator.default_params, scale, SPREAD_FACTOR)

    return TrainingFamily(
        name=name,
        category=generator.category,
        draw_params=draw_params,
        make=lambda rng, params: generator.generate(rng, params),
        density_kg_m3=generator.density_kg_m3,
        material=generator.material,
        rgba=generator.rgba,
    )


# --- generic shapes ---------------------------------------------------------------------------


@dataclass(frozen=True)
class GenericBoxParams:
    """A box; it is turned onto its largest stable face. Side lengths [m]."""

    extents_m: tuple[float, float, float]


@dataclass(frozen=True)
class GenericCylinderParams:
    """A cylinder (``sides`` >= 24) or prism, standing or lying on a flat. Sizes [m]."""

    diameter_m: float
    length_m: float
    sides: int
    lying: bool


@dataclass(frozen=True)
class ConvexBlobParams:
    """The hull of ``n_points`` random points in an ellipsoid of semi-axes ``semi_axes_m``."""

    semi_axes_m: tuple[float, float, float]
    n_points: int


@dataclass(frozen=True)
class PieceSpec:
    """One piece of a non-convex blob: a box or capsule, centre [m], yaw [rad], sizes [m]."""

    kind: str
    centre_m: tuple[float, float, float]
    yaw_rad: float
    size_m: tuple[float, float, float]


@dataclass(frozen=True)
class NonConvexBlobParams:
    """Two to four overlapping boxes and capsules, chained (an L, a T, a bent bar...)."""

    pieces: tuple[PieceSpec, ...]


def _draw_box(rng: np.random.Generator) -> GenericBoxParams:
    across = rng.uniform(0.02, 0.075)  # one side fits between the fingers
    return GenericBoxParams(
        (float(rng.uniform(across, 0.18)), float(across), float(rng.uniform(0.015, 0.08)))
    )


def _make_box(rng: np.random.Generator, p: GenericBoxParams) -> Solid:
    del rng
    return box_solid(p.extents_m)


def _draw_cylinder(rng: np.random.Generator) -> GenericCylinderParams:
    lying = bool(rng.random() < 0.5)
    return GenericCylinderParams(
        diameter_m=float(rng.uniform(0.02, 0.075)),
        length_m=float(rng.uniform(0.06, 0.18) if lying else rng.uniform(0.03, 0.13)),
        sides=int(rng.choice([5, 6, 8, 10, 32])),
        lying=lying,
    )


def _make_cylinder(rng: np.random.Generator, p: GenericCylinderParams) -> Solid:
    del rng
    r = p.diameter_m / 2.0
    solid = revolve(
        np.array([(0.0, 0.0), (r, 0.0), (r, p.length_m), (0.0, p.length_m)]), sections=p.sides
    )
    if not p.lying:
        return solid
    # Roll half a side so a flat faces down (a round one is held by rest_stably's facet).
    solid = solid.transformed(trimesh.transformations.rotation_matrix(np.pi / p.sides, [0, 0, 1]))
    return solid.transformed(trimesh.transformations.rotation_matrix(np.pi / 2.0, [0, 1, 0]))


def _draw_convex_blob(rng: np.random.Generator) -> ConvexBlobParams:
    axes = np.sort(rng.uniform([0.012, 0.012, 0.01], [0.07, 0.04, 0.04]))[::-1]
    semi_axes_m = (float(axes[0]), float(axes[1]), float(axes[2]))
    return ConvexBlobParams(semi_axes_m, int(rng.integers(10, 40)))


def _make_convex_blob(rng: np.random.Generator, p: ConvexBlobParams) -> Solid:
    directions = rng.standard_normal((p.n_points, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    radii = rng.uniform(0.7, 1.0, (p.n_points, 1))
    return convex_solid(directions * radii * np.asarray(p.semi_axes_m))


def _draw_nonconvex_blob(rng: np.random.Generator) -> NonConvexBlobParams:
    pieces = []
    anchor, heading = np.zeros(3), float(rng.uniform(-np.pi, np.pi))
    for _ in range(int(rng.integers(2, 5))):
        length = float(rng.uniform(0.03, 0.08))
        width = float(rng.uniform(0.015, 0.04))
        height = float(rng.uniform(0.012, 0.04))
        heading += float(rng.uniform(-0.6 * np.pi, 0.6 * np.pi))
        along = np.array([np.cos(heading), np.sin(heading), 0.0])
        centre = anchor + along * length * 0.4
        kind = "box" if rng.random() < 0.5 else "capsule"
        size = (length, width, height if kind == "box" else width)
        centre_m = (float(centre[0]), float(centre[1]), float(centre[2]))
        pieces.append(PieceSpec(kind, centre_m, heading, size))
        anchor = centre + along * length * 0.4
    return NonConvexBlobParams(tuple(pieces))


def _make_nonconvex_blob(rng: np.random.Generator, p: NonConvexBlobParams) -> Solid:
    del rng
    solids = []
    for piece in p.pieces:
        length, width, height = piece.size_m
        if piece.kind == "box":
            solid = box_solid(piece.size_m)
        else:  # a capsule along x, ``width`` thick
            capsule = trimesh.creation.capsule(
                height=length - width, radius=width / 2, count=[8, 8]
            )
            capsule.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
            solid = convex_solid(capsule.vertices)
        pose = trimesh.transformations.rotation_matrix(piece.yaw_rad, [0, 0, 1])
        pose[:3, 3] = [piece.centre_m[0], piece.centre_m[1], height / 2]
        solids.append(solid.transformed(pose))
    return union(solids)


def _generic(
    name: str, draw, make, density_kg_m3: float, material: str = "plastic"
) -> TrainingFamily:
    return TrainingFamily(
        name=name,
        category=GENERIC_CATEGORY,
        draw_params=draw,
        make=lambda rng, params: to_object_frame(rest_stably(make(rng, params))),
        density_kg_m3=density_kg_m3,
        material=material,
        rgba=(0.6, 0.6, 0.6, 1.0),
    )


#: The generic shape families, by name.
GENERIC_FAMILIES: dict[str, TrainingFamily] = {
    f.name: f
    for f in (
        _generic("generic_box", _draw_box, _make_box, 400.0),
        _generic("generic_cylinder", _draw_cylinder, _make_cylinder, 600.0),
        _generic("generic_convex_blob", _draw_convex_blob, _make_convex_blob, 700.0),
        _generic("generic_nonconvex_blob", _draw_nonconvex_blob, _make_nonconvex_blob, 600.0),
        # Steel jaws and pivot with lighter grips, like the benchmark's pliers.
        _generic("generic_hinged_tool", draw_hinged_tool, make_hinged_tool, 4000.0, "metal"),
        # Thin-walled plastic: about a polypropylene or ABS container's density.
        _generic("generic_rim_container", draw_rim_container, make_rim_container, 1000.0),
        # A metal blade on a plastic or wooden grip, averaged.
        _generic("generic_flat_tool", draw_flat_tool, make_flat_tool, 3000.0, "metal"),
    )
}

#: Every training family: the familiar generators (registry order), then the generic shapes.
TRAINING_FAMILIES: Registry[TrainingFamily] = Registry("training family", "training families")
for _family in [
    *(_familiar_family(name) for name, g in GENERATORS.items() if g.split == "familiar"),
    *GENERIC_FAMILIES.values(),
]:
    TRAINING_FAMILIES.register(_family.name, _family)


def get_family(name: str) -> TrainingFamily:
    """The training family ``name``; a UserError lists the valid names otherwise."""
    return TRAINING_FAMILIES.lookup(name)


# --- instances --------------------------------------------------------------------------------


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
