"""Solids of revolution about the z axis, from a profile in the (r, z) half-plane."""

from __future__ import annotations

import numpy as np
import trimesh
from shapely.geometry import Polygon

from simgrasp.objects.shapes.convex2d import convex_partition
from simgrasp.objects.shapes.solid import Solid

#: A piece whose inner radius is below this touches the axis and becomes one convex part [m].
_AXIS_TOL_M = 1e-6
#: Most meridians of a convex part around the axis.
_MAX_AXIS_STEPS = 24


def revolve(
    profile_rz_m: np.ndarray,
    *,
    sections: int = 48,
    collision_sectors: int = 12,
    tolerance_m: float = 0.001,
) -> Solid:
    """Revolve a closed profile about the z axis.

    Args:
        profile_rz_m: (N, 2) vertices ``(r, z)`` [m] of a simple polygon with ``r >= 0``; either
            an open chain whose first and last vertices lie on the axis (``r = 0``; a solid or
            a cup-like body) or a closed loop off the axis (a ring). Do not repeat the first
            vertex.
        sections: angular segments of the visual mesh.
        collision_sectors: angular sectors that a piece of the profile away from the axis is
            cut into, each one convex part (a ring's hull would fill its hole).
        tolerance_m: how far a convex part may deviate from the profile [m].

    Returns:
        The solid, z up; its convex parts are the profile's convex pieces, revolved (whole if a
        piece touches the axis, else per sector).
    """
    profile = np.asarray(profile_rz_m, dtype=float)
    on_axis = profile[[0, -1], 0] <= _AXIS_TOL_M
    if on_axis.all():
        line = profile
    else:
        line = np.vstack([profile, profile[:1]])
    visual = trimesh.creation.revolve(line, sections=sections)
    if visual.volume < 0:
        visual.invert()
    # Every k-th visual meridian, so the part is inscribed in the visual mesh.
    axis_steps = sections // int(np.ceil(sections / _MAX_AXIS_STEPS))
    parts: list[trimesh.Trimesh] = []
    for piece in convex_partition(Polygon(profile), tolerance_m):
        rz = np.asarray(piece.exterior.coords)[:-1]
        if rz[:, 0].min() <= _AXIS_TOL_M:
            parts.append(_revolved_points(rz, 0.0, 2.0 * np.pi, axis_steps))
        else:
            edges = np.linspace(0.0, 2.0 * np.pi, collision_sectors + 1)
            parts.extend(
                _revolved_points(rz, a, b, 2) for a, b in zip(edges[:-1], edges[1:], strict=True)
            )
    return Solid(visual=visual, convex_parts=tuple(parts))


def _revolved_points(rz: np.ndarray, start_rad: float, stop_rad: float, steps: int):
    """The convex hull of ``rz`` (M, 2) swept from ``start_rad`` to ``stop_rad`` in ``steps``."""
    angles = np.linspace(start_rad, stop_rad, steps + 1)  # (S,)
    r, z = rz[:, 0][None, :], rz[:, 1][None, :]  # (1, M)
    points = np.stack(
        [
            r * np.cos(angles)[:, None],
            r * np.sin(angles)[:, None],
            np.broadcast_to(z, (len(angles), rz.shape[0])),
        ],
        axis=-1,
    ).reshape(-1, 3)
    return trimesh.convex.convex_hull(points)
