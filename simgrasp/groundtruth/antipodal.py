"""Antipodal grasps of a parallel-jaw gripper on a triangle mesh (geometry only, no physics).

A grasp is a pair of surface points ``a`` and ``b`` that the two jaws squeeze along the
*grasp axis* ``(b - a) / |b - a|``. It is antipodal (force closure with two soft-finger
contacts under Coulomb friction ``mu``) when each contact's inward normal lies within the
friction cone, of half-angle ``atan(mu)``, about the line of squeeze:
``angle(-normal_a, axis) <= atan(mu)`` and ``angle(normal_b, axis) <= atan(mu)``, with outward
unit normals ``normal_a`` and ``normal_b``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from trimesh.ray.ray_triangle import RayMeshIntersector

#: How far inside the surface a ray starts, so it does not hit its own face [m].
_RAY_OFFSET_M = 1e-5


@dataclass(frozen=True)
class AntipodalGrasps:
    """K antipodal grasps, all in the mesh's frame [m].

    Attributes:
        contact_a, contact_b: (K, 3) the two contact points.
        normal_a, normal_b: (K, 3) outward unit surface normals there.
        centre: (K, 3) midpoint of the contacts (where the gripper's TCP goes).
        axis: (K, 3) unit grasp axis, from ``contact_a`` to ``contact_b``.
        width_m: (K,) distance between the contacts (the jaw opening needed) [m].
        quality: (K,) cosine of the worse of the two normal-to-axis angles, in
            ``[cos(atan(mu)), 1]``; 1 is a perfectly antipodal pair.
    """

    contact_a: np.ndarray
    contact_b: np.ndarray
    normal_a: np.ndarray
    normal_b: np.ndarray
    centre: np.ndarray
    axis: np.ndarray
    width_m: np.ndarray
    quality: np.ndarray

    def __len__(self) -> int:
        return len(self.width_m)

    def transformed(self, T_new_mesh: np.ndarray) -> AntipodalGrasps:
        """The same grasps with points and directions mapped by the 4x4 rigid transform
        ``T_new_mesh`` (e.g. ``T_world_object``)."""
        rotation, translation = T_new_mesh[:3, :3], T_new_mesh[:3, 3]

        def point(p: np.ndarray) -> np.ndarray:
            return p @ rotation.T + translation

        def direction(d: np.ndarray) -> np.ndarray:
            return d @ rotation.T

        return AntipodalGrasps(
            contact_a=point(self.contact_a),
            contact_b=point(self.contact_b),
            normal_a=direction(self.normal_a),
            normal_b=direction(self.normal_b),
            centre=point(self.centre),
            axis=direction(self.axis),
            width_m=self.width_m.copy(),
            quality=self.quality.copy(),
        )

    def select(self, keep: np.ndarray) -> AntipodalGrasps:
        """The grasps picked by the boolean mask or index array ``keep``."""
        return AntipodalGrasps(
            **{name: getattr(self, name)[keep] for name in self.__dataclass_fields__}
        )


def sample_surface(
    mesh: trimesh.Trimesh, rng: np.random.Generator, n_samples: int
) -> tuple[np.ndarray, np.ndarray]:
    """``n_samples`` points uniformly over the surface by area, and their faces' indices.

    Returns:
        points (n, 3) [m] and face indices (n,).
    """
    areas = np.asarray(mesh.area_faces, dtype=float)
    faces = rng.choice(len(areas), size=n_samples, p=areas / areas.sum())
    u, v = rng.random(n_samples), rng.random(n_samples)
    flip = u + v > 1.0
    u[flip], v[flip] = 1.0 - u[flip], 1.0 - v[flip]
    tri = np.asarray(mesh.triangles)[faces]  # (n, 3, 3)
    points = tri[:, 0] + u[:, None] * (tri[:, 1] - tri[:, 0]) + v[:, None] * (tri[:, 2] - tri[:, 0])
    return points, faces


def sample_antipodal_grasps(
    mesh: trimesh.Trimesh,
    rng: np.random.Generator,
    n_samples: int,
    max_width_m: float,
    friction_coef: float,
    min_width_m: float = 0.002,
) -> AntipodalGrasps:
    """Antipodal grasps of a watertight ``mesh`` found from ``n_samples`` surface samples.

    Each sample ``a`` (uniform over the surface area, drawn with ``rng``) casts a ray along
    its inward normal; the ray's first exit from the solid is ``b`` (one wall or body), and
    where the ray crosses more of the object, its last exit gives a second pair spanning it
    whole (a cup across its diameter, both handles of pliers). The pair is kept when
    ``b``'s normal lies within the friction cone of half-angle ``atan(friction_coef)`` about
    the axis ``a -> b`` (the cone condition at ``a`` holds by construction) and
    ``min_width_m <= |b - a| <= max_width_m``. At most ``2 n_samples`` grasps are returned,
    first-exit pairs in sample order, then spanning pairs; the same ``rng`` state gives the
    same grasps.
    """
    points, faces = sample_surface(mesh, rng, n_samples)
    normal_a = np.asarray(mesh.face_normals)[faces]  # (n, 3)
    origins = points - _RAY_OFFSET_M * normal_a
    first, last = _extreme_hits(mesh, origins, -normal_a)
    # The first exit spans one wall or body; the last exit, where the ray leaves the object
    # for good, spans it whole (across a cup, or both handles of pliers) when they differ.
    far = np.linalg.norm(last[0] - first[0][np.searchsorted(first[1], last[1])], axis=1) > 1e-3
    hit_points = np.concatenate([first[0], last[0][far]])
    ray_index = np.concatenate([first[1], last[1][far]])
    hit_faces = np.concatenate([first[2], last[2][far]])
    a = points[ray_index]
    n_a = normal_a[ray_index]
    n_b = np.asarray(mesh.face_normals)[hit_faces]
    offset = hit_points - a
    width = np.linalg.norm(offset, axis=1)
    valid = width > 0.0
    axis = np.zeros_like(offset)
    axis[valid] = offset[valid] / width[valid, None]
    cos_a = np.einsum("ij,ij->i", -n_a, axis)
    cos_b = np.einsum("ij,ij->i", n_b, axis)
    quality = np.minimum(cos_a, cos_b)
    cone = np.cos(np.arctan(friction_coef))
    keep = valid & (quality >= cone) & (width >= min_width_m) & (width <= max_width_m)
    return AntipodalGrasps(
        contact_a=a[keep],
        contact_b=hit_points[keep],
        normal_a=n_a[keep],
        normal_b=n_b[keep],
        centre=(a[keep] + hit_points[keep]) / 2.0,
        axis=axis[keep],
        width_m=width[keep],
        quality=quality[keep],
    )


def _extreme_hits(
    mesh: trimesh.Trimesh, origins: np.ndarray, directions: np.ndarray
) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """For each ray that hits, its nearest and its farthest hit, each as points (H, 3), ray
    indices (H,) ascending, face indices (H,)."""
    locations, rays, tris = RayMeshIntersector(mesh).intersects_location(
        origins, directions, multiple_hits=True
    )
    if len(rays) == 0:
        empty = np.zeros((0, 3)), np.zeros(0, dtype=int), np.zeros(0, dtype=int)
        return empty, empty
    distance = np.einsum("ij,ij->i", locations - origins[rays], directions[rays])
    ahead = distance > 0.0
    locations, rays, tris, distance = locations[ahead], rays[ahead], tris[ahead], distance[ahead]
    order = np.lexsort((tris, distance, rays))  # by ray, then nearest, ties by face
    rays_sorted = rays[order]
    first = np.ones(len(order), dtype=bool)
    first[1:] = rays_sorted[1:] != rays_sorted[:-1]
    last = np.ones(len(order), dtype=bool)
    last[:-1] = rays_sorted[1:] != rays_sorted[:-1]
    near, far = order[first], order[last]
    return (locations[near], rays[near], tris[near]), (locations[far], rays[far], tris[far])
