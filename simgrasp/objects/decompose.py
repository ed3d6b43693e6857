"""Convex decomposition of arbitrary watertight meshes (user meshes), and the per-part vertex
budget every collision part of the library obeys."""

from __future__ import annotations

import coacd
import numpy as np
import trimesh

#: Most convex parts one object gets.
MAX_PARTS = 32
#: Most vertices one convex part keeps (MuJoCo collides with each part's hull).
MAX_PART_VERTICES = 96
#: A mesh whose hull is at most this much larger (by volume) counts as convex.
CONVEX_VOLUME_SLACK = 0.03


def limit_vertices(part: trimesh.Trimesh, max_vertices: int = MAX_PART_VERTICES) -> trimesh.Trimesh:
    """The convex hull of at most ``max_vertices`` of ``part``'s hull vertices.

    Vertices are kept by farthest-point sampling (deterministic), so the result is inscribed
    in ``part``: its vertices are a subset of ``part``'s.
    """
    hull = part if part.is_convex else part.convex_hull
    points = np.asarray(hull.vertices)  # (V, 3)
    if len(points) <= max_vertices:
        return hull
    chosen = [int(np.argmax(np.linalg.norm(points - points.mean(axis=0), axis=1)))]
    distance = np.linalg.norm(points - points[chosen[0]], axis=1)
    for _ in range(max_vertices - 1):
        chosen.append(int(np.argmax(distance)))
        distance = np.minimum(distance, np.linalg.norm(points - points[chosen[-1]], axis=1))
    return trimesh.convex.convex_hull(points[chosen])


def convex_decomposition(
    mesh: trimesh.Trimesh,
    *,
    max_parts: int = MAX_PARTS,
    max_vertices: int = MAX_PART_VERTICES,
    concavity: float = 0.04,
    seed: int = 0,
) -> list[trimesh.Trimesh]:
    """Split a watertight mesh into convex parts whose union follows its shape.

    A mesh that is nearly convex (hull volume within :data:`CONVEX_VOLUME_SLACK`) becomes its
    hull; any other goes through CoACD (approximate convex decomposition, deterministic for a
    given ``seed``) with at most ``max_parts`` parts and the given ``concavity`` threshold
    (relative to the mesh's size). Each part keeps at most ``max_vertices`` vertices.
    """
    hull = mesh.convex_hull
    if hull.volume <= abs(mesh.volume) * (1.0 + CONVEX_VOLUME_SLACK):
        return [limit_vertices(hull, max_vertices)]
    coacd.set_log_level("error")
    pieces = coacd.run_coacd(
        coacd.Mesh(np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int32)),
        threshold=concavity,
        max_convex_hull=max_parts,
        preprocess_mode="off",
        seed=seed,
    )
    return [limit_vertices(trimesh.Trimesh(v, f), max_vertices) for v, f in pieces]
