"""Write a folder of outside meshes for ``simgrasp run --objects-dir``: bent wave blobs.

The method is one the object library does not use: a subdivided icosphere whose radius is
modulated by a sum of random plane waves over the sphere (``r(u) = exp(sum_k a_k sin(f_k . u
+ phi_k))``), stretched along random axes, bent along its long axis (``z += c x^2``) and
scaled so its longest side is 9-12 cm. Like scans and CAD exports, some files carry the
defects users' meshes have: small holes, one large hole, inverted normals, unmerged
(duplicate) vertices, floating specks, and a dense 80k-triangle surface.

    python scripts/user_meshes/generate_blobs.py OUT_DIR [--count 32] [--seed 0]

Deterministic for a given seed; OBJ written by hand (``v``/``f`` lines, metres).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import trimesh

#: Defects by mesh index (the rest are clean): what a scanner or an exporter leaves behind.
DEFECTS = {
    1: "small_hole", 5: "small_hole", 9: "small_hole", 13: "small_hole", 17: "small_hole",
    2: "inverted", 6: "inverted", 10: "inverted", 14: "inverted",
    3: "duplicate_vertices", 7: "duplicate_vertices", 11: "duplicate_vertices",
    4: "specks", 8: "specks", 12: "specks", 16: "specks",
    20: "large_hole", 22: "dense", 26: "dense",
}  # fmt: skip
LONGEST_SIDE_M = (0.09, 0.12)


def wave_blob(rng: np.random.Generator, subdivisions: int) -> trimesh.Trimesh:
    """One bent wave blob, longest side in :data:`LONGEST_SIDE_M` [m]."""
    sphere = trimesh.creation.icosphere(subdivisions=subdivisions)
    unit = np.asarray(sphere.vertices)  # (V, 3) on the unit sphere
    waves = int(rng.integers(3, 7))
    frequencies = rng.normal(size=(waves, 3)) * rng.uniform(1.0, 3.0, size=(waves, 1))
    phases = rng.uniform(0, 2 * np.pi, size=waves)
    amplitudes = rng.uniform(0.05, 0.3, size=waves)
    log_radius = (amplitudes * np.sin(unit @ frequencies.T + phases)).sum(axis=1)  # (V,)
    points = unit * np.exp(log_radius)[:, None]
    points *= rng.uniform([1.0, 0.3, 0.3], [1.0, 0.75, 0.7])  # long along x
    points[:, 2] += rng.uniform(-0.6, 0.6) * points[:, 0] ** 2  # bend
    rotation = trimesh.transformations.rotation_matrix(rng.uniform(0, 2 * np.pi), [0, 0, 1])
    points = points @ rotation[:3, :3].T
    extent = np.ptp(points, axis=0).max()
    points *= rng.uniform(*LONGEST_SIDE_M) / extent
    return trimesh.Trimesh(points, sphere.faces, process=False)


def with_defect(mesh: trimesh.Trimesh, defect: str, rng: np.random.Generator) -> tuple:
    """``(vertices, faces)`` of ``mesh`` with ``defect`` (OBJ-ready, 0-based faces)."""
    vertices, faces = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    if defect in ("small_hole", "large_hole"):
        centres = vertices[faces].mean(axis=1)
        seed_point = centres[rng.integers(len(centres))]
        radius_m = 0.004 if defect == "small_hole" else 0.03
        faces = faces[np.linalg.norm(centres - seed_point, axis=1) > radius_m]
    elif defect == "inverted":
        faces = faces[:, ::-1]
    elif defect == "duplicate_vertices":
        vertices, faces = vertices[faces].reshape(-1, 3), np.arange(3 * len(faces)).reshape(-1, 3)
    elif defect == "specks":
        pieces = [(vertices, faces)]
        for _ in range(int(rng.integers(2, 5))):
            speck = trimesh.creation.icosphere(subdivisions=1, radius=rng.uniform(5e-4, 1.5e-3))
            offset = vertices[rng.integers(len(vertices))] * 1.08
            pieces.append((np.asarray(speck.vertices) + offset, np.asarray(speck.faces)))
        counts = np.cumsum([0] + [len(v) for v, _ in pieces[:-1]])
        vertices = np.concatenate([v for v, _ in pieces])
        faces = np.concatenate([f + c for (_, f), c in zip(pieces, counts, strict=True)])
    return vertices, faces


def write_obj(path: Path, vertices: np.ndarray, faces: np.ndarray) -> None:
    lines = [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    path.write_text("\n".join(lines) + "\n")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("--count", type=int, default=32)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for index in range(args.count):
        rng = np.random.default_rng([args.seed, index])
        defect = DEFECTS.get(index, "clean")
        mesh = wave_blob(rng, subdivisions=6 if defect == "dense" else 4)
        vertices, faces = with_defect(mesh, defect, rng)
        write_obj(args.out / f"blob_{index:02d}_{defect}.obj", vertices, faces)
    print(f"wrote {args.count} meshes to {args.out}")


if __name__ == "__main__":
    main()
