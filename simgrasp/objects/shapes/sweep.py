"""Tubes: a convex cross-section swept along a 3D centreline."""

from __future__ import annotations

import numpy as np
import trimesh

from simgrasp.objects.shapes.solid import Solid


def sweep(
    section_uv_m: np.ndarray,
    path_m: np.ndarray,
    scale: np.ndarray | None = None,
    *,
    up: tuple[float, float, float] = (0.0, 0.0, 1.0),
    collision_segments: int = 6,
) -> Solid:
    """Sweep a convex cross-section along a polyline.

    Args:
        section_uv_m: (M, 2) convex polygon, counter-clockwise, in the section plane [m];
            ``u`` maps to the path's normal (the component of ``up`` across the tangent),
            ``v`` to the binormal.
        path_m: (N, 3) centreline points [m], N >= 2, no sharp reversals; no tangent
            parallel to ``up``.
        scale: (N,) or (N, 2) scale of the section at each point (default 1).
        up: the direction that the section's ``u`` axis leans towards.
        collision_segments: the path is split into this many runs of stations; each run's
            hull is one convex part.

    Returns:
        A watertight tube with flat end caps.
    """
    section = np.asarray(section_uv_m, dtype=float)  # (M, 2)
    path = np.asarray(path_m, dtype=float)  # (N, 3)
    n, m = len(path), len(section)
    s = (
        np.ones((n, 2))
        if scale is None
        else np.broadcast_to(np.asarray(scale, dtype=float).reshape(n, -1), (n, 2))
    )
    tangent = np.gradient(path, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    up_dir = np.asarray(up, dtype=float)
    normal = up_dir - tangent * (tangent @ up_dir)[:, None]
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    binormal = np.cross(tangent, normal)
    rings = (
        path[:, None, :]
        + (section[None, :, 0] * s[:, None, 0])[..., None] * normal[:, None, :]
        + (section[None, :, 1] * s[:, None, 1])[..., None] * binormal[:, None, :]
    )  # (N, M, 3)
    vertices = np.vstack([rings.reshape(-1, 3), path[[0, -1]]])
    faces = []
    for i in range(n - 1):
        for j in range(m):
            a, b = i * m + j, i * m + (j + 1) % m
            c, d = a + m, b + m
            faces += [(a, b, d), (a, d, c)]
    start, end = n * m, n * m + 1
    for j in range(m):
        faces.append((start, (j + 1) % m, j))
        faces.append((end, (n - 1) * m + j, (n - 1) * m + (j + 1) % m))
    visual = trimesh.Trimesh(vertices=vertices, faces=np.array(faces), process=True)
    if visual.volume < 0:
        visual.invert()
    bounds = np.linspace(0, n - 1, collision_segments + 1).round().astype(int)
    parts = tuple(
        trimesh.convex.convex_hull(rings[a : b + 1].reshape(-1, 3))
        for a, b in zip(bounds[:-1], bounds[1:], strict=True)
        if b > a
    )
    return Solid(visual=visual, convex_parts=parts)
