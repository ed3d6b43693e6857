"""Turn a solid onto a face it rests on stably, as close as possible to its designed pose."""

from __future__ import annotations

import numpy as np
import trimesh

from simgrasp.objects.shapes.solid import Solid

#: Rotations smaller than this are skipped, so a solid already at rest is left bit-identical.
_MIN_ANGLE_RAD = 1e-6


def rest_stably(solid: Solid) -> Solid:
    """``solid`` rotated so that it lies at rest on a table below it.

    A rigid body of uniform density rests on a facet of its convex hull when its centre of
    mass projects into that facet. Of those facets, the one whose outward normal is nearest
    to -z (the designed bottom) is turned to face straight down.
    """
    mesh = solid.visual
    hull = mesh.convex_hull
    com = np.asarray(mesh.center_mass)
    normals = np.asarray(hull.face_normals)
    in_facet = np.zeros(len(hull.faces), dtype=bool)
    groups = [np.asarray(f) for f in hull.facets]
    for f in groups:
        in_facet[f] = True
    groups += [np.array([i]) for i in np.flatnonzero(~in_facet)]
    best, best_score = None, -np.inf
    for group in groups:
        normal = normals[group].mean(axis=0)
        normal /= np.linalg.norm(normal)
        score = -normal[2]
        if score <= best_score:
            continue
        tri = np.asarray(hull.triangles)[group]  # (F, 3, 3)
        foot = com + np.dot(tri[0, 0] - com, normal) * normal  # COM projected on the plane
        if _inside_any(tri, foot):
            best, best_score = normal, score
    if best is None or np.arccos(np.clip(-best[2], -1.0, 1.0)) < _MIN_ANGLE_RAD:
        return solid
    rotation = trimesh.geometry.align_vectors(best, [0.0, 0.0, -1.0])
    return solid.transformed(rotation)


def _inside_any(triangles: np.ndarray, point: np.ndarray) -> bool:
    """Whether ``point`` (3,), on the triangles' common plane, lies in any of ``triangles``
    (F, 3, 3)."""
    bary = trimesh.triangles.points_to_barycentric(triangles, np.tile(point, (len(triangles), 1)))
    return bool(np.any(np.all(bary >= -1e-9, axis=1)))
