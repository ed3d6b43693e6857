"""Regenerate the object library: ``python -m simgrasp.objects.build [--out DIR | --check]``.

For every registered generator, the benchmark instance (fixed seed, default params) is
written to ``<out>/<name>/visual.obj`` and ``collision_XX.obj``, and all of them are listed
in ``<out>/manifest.json``. The output is byte-for-byte deterministic on one machine; across
CPUs, flat regions may be triangulated differently (:mod:`.deviation`), so ``--check``
rebuilds into a temporary folder and compares every mesh with the committed one as geometry.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from simgrasp.objects.asset import ObjectAsset
from simgrasp.objects.decompose import limit_vertices
from simgrasp.objects.deviation import MeshDeviation, MeshTolerance, mesh_deviation
from simgrasp.objects.generators import BENCHMARK_SEED, CATEGORIES, GENERATORS
from simgrasp.objects.generators.registry import ObjectGenerator
from simgrasp.objects.manifest import LIBRARY_DIR, read_manifest, record_from_asset, write_manifest
from simgrasp.objects.meshfile import load_mesh, write_object_meshes

_SPLIT_ORDER = ("familiar", "unseen")


def library_order() -> list[ObjectGenerator]:
    """Generators in the paper's table order: split, then category, then registration."""
    order = list(GENERATORS)
    return sorted(
        GENERATORS.values(),
        key=lambda g: (
            _SPLIT_ORDER.index(g.split),
            CATEGORIES.index(g.category),
            order.index(g.name),
        ),
    )


def build_object(generator: ObjectGenerator, out_dir: Path) -> dict:
    """Write one benchmark object under ``out_dir/<name>/``; returns its manifest record."""
    solid = generator.benchmark_instance()
    parts = [limit_vertices(p) for p in solid.convex_parts]
    directory = out_dir / generator.name
    visual_name, collision_names, sha = write_object_meshes(solid.visual, parts, directory)
    written = load_mesh(directory / visual_name)  # sizes from the rounded file, not the solid
    lo, hi = written.bounds
    extent_m = hi - lo
    asset = ObjectAsset(
        name=generator.name,
        category=generator.category,
        split=generator.split,
        mass_kg=generator.mass_kg(solid),
        material=generator.material,
        visual_mesh=directory / visual_name,
        collision_meshes=tuple(directory / n for n in collision_names),
        size_m=(float(extent_m[0]), float(extent_m[1]), float(extent_m[2])),
        rgba=generator.rgba,
        transparent=generator.transparent,
    )
    return record_from_asset(
        asset,
        out_dir,
        generator=f"{generator.make.__module__}.{generator.make.__name__}",
        seed=BENCHMARK_SEED,
        params=dataclasses.asdict(generator.default_params),
        visual_sha256=sha,
    )


def build_library(out_dir: Path = LIBRARY_DIR) -> list[dict]:
    """Regenerate every object and the manifest under ``out_dir``; returns the records."""
    out_dir.mkdir(parents=True, exist_ok=True)
    records = [build_object(g, out_dir) for g in library_order()]
    write_manifest(records, out_dir)
    return records


#: Manifest fields that may differ between a rebuild and the committed library: the hash of
#: a visual mesh whose flat regions another CPU triangulated differently.
_MACHINE_DEPENDENT_FIELDS = frozenset({"visual_sha256"})


@dataclass(frozen=True)
class FileDeviation:
    """One rebuilt mesh file against its committed twin (``file`` relative to the library);
    ``same_bytes``: the two files are byte-identical."""

    object_name: str
    file: str
    deviation: MeshDeviation
    same_bytes: bool


def compare_libraries(built_dir: Path, committed_dir: Path = LIBRARY_DIR) -> list[FileDeviation]:
    """Every mesh of the library in ``built_dir`` against ``committed_dir``'s, as geometry.

    Raises:
        ValueError: the two manifests differ in anything but the visual meshes' hashes
            (another object list, mass, size, params or number of collision parts).
    """
    built, committed = read_manifest(built_dir), read_manifest(committed_dir)
    if [r["name"] for r in built] != [r["name"] for r in committed]:
        raise ValueError("the rebuilt library holds other objects than the committed one")
    deviations = []
    for new, old in zip(built, committed, strict=True):
        fields = sorted(k for k in new.keys() | old.keys() if new.get(k) != old.get(k))
        if set(fields) - _MACHINE_DEPENDENT_FIELDS:
            raise ValueError(f"{new['name']}: the rebuilt manifest record differs in {fields}")
        for file in [new["visual_mesh"], *new["collision_meshes"]]:
            deviation = mesh_deviation(load_mesh(built_dir / file), load_mesh(committed_dir / file))
            same = (built_dir / file).read_bytes() == (committed_dir / file).read_bytes()
            deviations.append(FileDeviation(new["name"], file, deviation, same))
    return deviations


def _check(tolerance: MeshTolerance = MeshTolerance()) -> int:
    """Rebuild into a temporary folder, print each object's worst deviation; 0 if all pass."""
    with tempfile.TemporaryDirectory() as tmp:
        build_library(Path(tmp))
        deviations = compare_libraries(Path(tmp))
    for name in dict.fromkeys(d.object_name for d in deviations):
        own = [d for d in deviations if d.object_name == name]
        d = max(own, key=lambda d: d.deviation.surface_m)
        other_bytes = [o.file.split("/")[-1] for o in own if not o.same_bytes]
        print(
            f"{name:18s} surface {1e6 * d.deviation.surface_m:6.2f} um  "
            f"bounds {1e6 * d.deviation.bounds_m:5.2f} um  volume {d.deviation.volume_rel:.1e}  "
            f"({d.file}); other bytes: {', '.join(other_bytes) or 'none'}"
        )
    failed = [d for d in deviations if not tolerance.accepts(d.deviation)]
    for d in failed:
        print(f"{d.object_name}: {d.file} is outside the tolerance {tolerance}", file=sys.stderr)
    identical = sum(d.same_bytes for d in deviations)
    print(f"{identical} of {len(deviations)} mesh files byte-identical to the committed ones")
    print(f"{len(deviations) - len(failed)} of {len(deviations)} meshes within {tolerance}")
    return 1 if failed else 0


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=LIBRARY_DIR, help="output folder")
    parser.add_argument(
        "--check",
        action="store_true",
        help="rebuild into a temporary folder and compare with the committed library",
    )
    args = parser.parse_args(argv)
    if args.check:
        sys.exit(_check())
    start = time.perf_counter()
    records = build_library(args.out)
    for r in records:
        size_cm = np.round(np.array(r["size_m"]) * 100.0, 1)
        print(
            f"{r['name']:18s} {r['category']:10s} {r['split']:8s} "
            f"{size_cm[0]:5.1f} x {size_cm[1]:5.1f} x {size_cm[2]:5.1f} cm  "
            f"{r['mass_kg']:.3f} kg  {len(r['collision_meshes']):2d} parts"
        )
    print(f"wrote {len(records)} objects to {args.out} in {time.perf_counter() - start:.1f} s")


if __name__ == "__main__":
    main()
