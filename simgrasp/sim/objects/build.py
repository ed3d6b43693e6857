"""Regenerate the object library: ``python -m simgrasp.sim.objects.build [--out DIR]``.

For every registered generator, the benchmark instance (fixed seed, default params) is
written to ``<out>/<name>/visual.obj`` and ``collision_XX.obj``, and all of them are listed
in ``<out>/manifest.json``. The output is byte-for-byte deterministic.
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

import numpy as np

from simgrasp.sim.objects.asset import ObjectAsset
from simgrasp.sim.objects.decompose import limit_vertices
from simgrasp.sim.objects.generators import BENCHMARK_SEED, CATEGORIES, GENERATORS
from simgrasp.sim.objects.generators.registry import ObjectGenerator
from simgrasp.sim.objects.manifest import LIBRARY_DIR, record_from_asset, write_manifest
from simgrasp.sim.objects.meshfile import load_mesh, write_object_meshes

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
    asset = ObjectAsset(
        name=generator.name,
        category=generator.category,
        split=generator.split,
        mass_kg=generator.mass_kg(solid),
        friction=generator.friction,
        visual_mesh=directory / visual_name,
        collision_meshes=tuple(directory / n for n in collision_names),
        size_m=tuple(float(v) for v in hi - lo),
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


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=LIBRARY_DIR, help="output folder")
    args = parser.parse_args(argv)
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
