"""Convex decomposition of arbitrary watertight meshes (user meshes), and the per-part vertex
budget every collision part of the library obeys.

Three decompositions, each a module-level function ``f(mesh, settings) -> list[Trimesh]``
with frozen settings, so a child process can run it (:mod:`.decomposition_chain` tries them
in turn): :func:`coacd_parts` (CoACD), :func:`vhacd_parts` (V-HACD, via ``vhacdx``) and
:func:`hull_parts` (the convex hull, one part). Every part keeps at most
:data:`MAX_PART_VERTICES` vertices (:func:`limit_vertices`).
"""

from __future__ import annotations

from dataclasses import dataclass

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


@dataclass(frozen=True)
class CoacdSettings:
    """Settings of one CoACD run (:func:`coacd_parts`).

    Attributes:
        concavity: the concavity threshold, relative to the mesh's size (CoACD's
            ``threshold``); larger gives fewer, coarser parts.
        max_parts: most convex parts.
        preprocess: let CoACD remesh the input first (its manifold preprocessing, at
            ``preprocess_resolution`` voxels per side), which avoids some of its crashes on
            meshes with thin or near-degenerate triangles.
        preprocess_resolution: voxels per side of that remeshing.
        seed: CoACD's random seed (its tree search is deterministic for a given seed).
    """

    concavity: float = 0.04
    max_parts: int = MAX_PARTS
    preprocess: bool = False
    preprocess_resolution: int = 50
    seed: int = 0


def coacd_parts(mesh: trimesh.Trimesh, settings: CoacdSettings) -> list[trimesh.Trimesh]:
    """CoACD's convex parts of a watertight ``mesh`` (at most ``settings.max_parts``)."""
    coacd.set_log_level("error")
    pieces = coacd.run_coacd(
        coacd.Mesh(np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int32)),
        threshold=settings.concavity,
        max_convex_hull=settings.max_parts,
        preprocess_mode="on" if settings.preprocess else "off",
        preprocess_resolution=settings.preprocess_resolution,
        seed=settings.seed,
    )
    return [limit_vertices(trimesh.Trimesh(v, f)) for v, f in pieces]


@dataclass(frozen=True)
class VhacdSettings:
    """Settings of one V-HACD run (:func:`vhacd_parts`; the names of ``vhacdx``'s arguments
    in brackets).

    Attributes:
        max_parts: most convex parts (``maxConvexHulls``).
        resolution_voxels: voxels of the volume it decomposes (``resolution``).
        max_error_percent: a part is split no further once its hull's volume is within this
            percentage of the voxels it covers (``minimumVolumePercentErrorAllowed``).
        max_recursion_depth: most levels of splitting (``maxRecursionDepth``).
    """

    max_parts: int = MAX_PARTS
    resolution_voxels: int = 100_000
    max_error_percent: float = 1.0
    max_recursion_depth: int = 10


def vhacd_parts(mesh: trimesh.Trimesh, settings: VhacdSettings) -> list[trimesh.Trimesh]:
    """V-HACD's convex parts of ``mesh`` (voxel based: it tolerates self-intersections and
    thin triangles that CoACD crashes on). Runs single-threaded."""
    from vhacdx import compute_vhacd  # imported where used: only a fallback needs it

    # vhacdx takes VTK-style faces: a count before each face's vertex indices.
    faces = np.column_stack((np.full(len(mesh.faces), 3), mesh.faces)).ravel().astype(np.uint32)
    pieces = compute_vhacd(
        np.asarray(mesh.vertices, dtype=np.float64),
        faces,
        maxConvexHulls=settings.max_parts,
        resolution=settings.resolution_voxels,
        minimumVolumePercentErrorAllowed=settings.max_error_percent,
        maxRecursionDepth=settings.max_recursion_depth,
        maxNumVerticesPerCH=MAX_PART_VERTICES,
        asyncACD=False,
    )
    return [limit_vertices(trimesh.Trimesh(v, np.asarray(f).reshape(-1, 3))) for v, f in pieces]


@dataclass(frozen=True)
class HullSettings:
    """The convex hull has no settings; this names it in a decomposition chain."""


def hull_parts(mesh: trimesh.Trimesh, settings: HullSettings) -> list[trimesh.Trimesh]:
    """``mesh``'s convex hull as its one part (concave regions are filled in)."""
    return [limit_vertices(mesh.convex_hull)]
