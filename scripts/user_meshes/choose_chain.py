"""Choose the decomposition chain's settings on training shapes (never benchmark objects).

For a few concave training shapes (:data:`simgrasp.objects.generators.training_families`,
drawn with their own seeds), every candidate step is run as the chain runs it (a child
process, a time cap) and scored by its time, its part count and the volume IoU of its parts'
union with the mesh (points sampled in the bounding box). Appends one JSON line per (shape,
candidate) to OUT.jsonl and prints it.

    python scripts/user_meshes/choose_chain.py OUT.jsonl [--shapes 6] [--seed 33] [--only NAME]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import trimesh

from simgrasp.objects.decompose import (
    CoacdSettings,
    HullSettings,
    VhacdSettings,
    coacd_parts,
    hull_parts,
    vhacd_parts,
)
from simgrasp.objects.decomposition_chain import DecompositionStep, _decompose_arrays
from simgrasp.objects.generators.training_families import TRAINING_FAMILIES
from simgrasp.objects.isolated import IsolatedStepError, run_isolated

#: Concave families: the ones a decomposition has work on.
FAMILIES = ("generic_nonconvex_blob", "generic_hinged_tool", "generic_rim_container", "banana")
CANDIDATES = (
    DecompositionStep("coacd (library settings)", coacd_parts, CoacdSettings(), 300.0),
    DecompositionStep(
        "coacd preprocessed r30 c0.06 s1", coacd_parts,
        CoacdSettings(concavity=0.06, preprocess=True, preprocess_resolution=30, seed=1), 300.0,
    ),
    DecompositionStep(
        "coacd preprocessed r50 c0.04 s1", coacd_parts,
        CoacdSettings(preprocess=True, preprocess_resolution=50, seed=1), 300.0,
    ),
    *(
        DecompositionStep(
            f"vhacd {k // 1000}k voxels", vhacd_parts, VhacdSettings(resolution_voxels=k), 300.0
        )
        for k in (50_000, 100_000, 400_000)
    ),
    DecompositionStep("convex hull", hull_parts, HullSettings(), 300.0),
)  # fmt: skip


def volume_iou(mesh: trimesh.Trimesh, parts: list[trimesh.Trimesh], rng, n: int = 6000) -> float:
    """IoU of ``mesh``'s volume and the union of the convex ``parts`` (Monte Carlo)."""
    low, high = mesh.bounds
    points = rng.uniform(low, high, size=(n, 3))  # (n, 3)
    in_mesh = mesh.contains(points)
    in_parts = np.zeros(n, dtype=bool)
    for part in parts:
        hull = part.convex_hull
        offsets = np.einsum("ij,ij->i", hull.face_normals, hull.triangles[:, 0])  # (F,)
        in_parts |= np.all(points @ hull.face_normals.T - offsets <= 1e-9, axis=1)
    return float((in_mesh & in_parts).sum() / max(1, (in_mesh | in_parts).sum()))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("--shapes", type=int, default=6)
    parser.add_argument("--seed", type=int, default=33)
    parser.add_argument("--only", default="", help="run the candidates whose name has this")
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    with args.out.open("a") as f:
        for index in range(args.shapes):
            family = TRAINING_FAMILIES.lookup(FAMILIES[index % len(FAMILIES)])
            shape_rng = np.random.default_rng([args.seed, index])
            mesh = family.make(shape_rng, family.draw_params(shape_rng)).visual
            for step in (c for c in CANDIDATES if args.only in c.method):
                started = time.monotonic()
                try:
                    parts = run_isolated(
                        _decompose_arrays,
                        (step.decompose, step.settings, mesh.vertices, mesh.faces),
                        step.max_s,
                    )
                    outcome, iou = "ok", volume_iou(mesh, parts, rng)
                except IsolatedStepError as error:
                    parts, outcome, iou = [], str(error), float("nan")
                row = {
                    "shape": f"{family.name}_{index}", "faces": len(mesh.faces),
                    "candidate": step.method, "outcome": outcome,
                    "seconds": round(time.monotonic() - started, 1), "parts": len(parts),
                    "iou": round(iou, 3),
                }  # fmt: skip
                f.write(json.dumps(row) + "\n")
                f.flush()
                print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
