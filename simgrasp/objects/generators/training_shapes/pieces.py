"""Flat-bottomed convex pieces that the training shape families are assembled from.

Every piece stands on the plane z = 0 (its bottom face lies in it), so a union of pieces
rests flat on a table. Points are in the design frame of the shape being built: x, y in
the table plane, z up; all sizes in metres.
"""

from __future__ import annotations

import numpy as np

from simgrasp.objects.shapes import Solid, convex_solid

#: Points of the circles that round pieces are made of.
CIRCLE_POINTS = 16


def _circle(centre_xy_m: np.ndarray, radius_m: float, z_m: float) -> np.ndarray:
    """(CIRCLE_POINTS, 3) points of a horizontal circle at height ``z_m`` [m]."""
    t = np.linspace(0.0, 2.0 * np.pi, CIRCLE_POINTS, endpoint=False)
    return np.column_stack(
        [
            centre_xy_m[0] + radius_m * np.cos(t),
            centre_xy_m[1] + radius_m * np.sin(t),
            np.full(CIRCLE_POINTS, z_m),
        ]
    )


def rounded_bar(
    start_xy_m: tuple[float, float] | np.ndarray,
    stop_xy_m: tuple[float, float] | np.ndarray,
    start_width_m: float,
    stop_width_m: float,
    thickness_m: float,
    bevel_m: float = 0.0,
) -> Solid:
    """A flat tapered bar with round ends (a tapered capsule seen from above).

    The convex hull of a disc of diameter ``start_width_m`` at ``start_xy_m`` and one of
    ``stop_width_m`` at ``stop_xy_m``, from z = 0 to ``thickness_m``. With ``bevel_m`` > 0 the
    top edge is chamfered: the sides stay vertical up to ``thickness_m - bevel_m`` and the
    top face is inset by ``bevel_m``, so no point of the top lies lower than that.
    """
    a, b = np.asarray(start_xy_m, dtype=float), np.asarray(stop_xy_m, dtype=float)
    ra, rb = start_width_m / 2.0, stop_width_m / 2.0
    bevel = min(bevel_m, 0.45 * min(ra, rb), 0.45 * thickness_m)
    rings = [_circle(a, ra, 0.0), _circle(b, rb, 0.0)]
    if bevel > 0.0:
        shoulder = thickness_m - bevel
        rings += [_circle(a, ra, shoulder), _circle(b, rb, shoulder)]
        rings += [_circle(a, ra - bevel, thickness_m), _circle(b, rb - bevel, thickness_m)]
    else:
        rings += [_circle(a, ra, thickness_m), _circle(b, rb, thickness_m)]
    return convex_solid(np.vstack(rings))


def disc(
    centre_xy_m: tuple[float, float] | np.ndarray, radius_m: float, thickness_m: float
) -> Solid:
    """A flat cylinder of ``radius_m`` from z = 0 to ``thickness_m`` [m]."""
    centre = np.asarray(centre_xy_m, dtype=float)
    return convex_solid(
        np.vstack([_circle(centre, radius_m, 0.0), _circle(centre, radius_m, thickness_m)])
    )


def slab(outline_xy_m: np.ndarray, thickness_m: float) -> Solid:
    """The convex hull of the 2D points ``outline_xy_m`` (N, 2), from z = 0 to ``thickness_m``."""
    outline = np.asarray(outline_xy_m, dtype=float)
    bottom = np.column_stack([outline, np.zeros(len(outline))])
    top = np.column_stack([outline, np.full(len(outline), thickness_m)])
    return convex_solid(np.vstack([bottom, top]))


def polygon_ring(
    centre_xy_m: tuple[float, float] | np.ndarray,
    semi_axes_m: tuple[float, float],
    heading_rad: float,
    sides: int,
    wall_m: float,
    thickness_m: float,
) -> list[Solid]:
    """A closed loop of ``sides`` round-ended bars along an ellipse (a finger ring).

    The bars' centrelines join the ``sides`` vertices of the ellipse of semi-axes
    ``semi_axes_m`` (along ``heading_rad`` and across it) centred at ``centre_xy_m``, the
    first vertex at the back end (``-heading``, where a handle joins it); each bar is
    ``wall_m`` wide and ``thickness_m`` thick. Returns the bars (union them).
    """
    centre = np.asarray(centre_xy_m, dtype=float)
    t = np.pi + np.linspace(0.0, 2.0 * np.pi, sides, endpoint=False)
    local = np.column_stack([semi_axes_m[0] * np.cos(t), semi_axes_m[1] * np.sin(t)])
    c, s = np.cos(heading_rad), np.sin(heading_rad)
    corners = centre + local @ np.array([[c, s], [-s, c]])
    return [
        rounded_bar(corners[i], corners[(i + 1) % sides], wall_m, wall_m, thickness_m)
        for i in range(sides)
    ]


def along(heading_rad: float, distance_m: float) -> np.ndarray:
    """The (2,) point ``distance_m`` from the origin in the direction ``heading_rad``."""
    return distance_m * np.array([np.cos(heading_rad), np.sin(heading_rad)])


def uniform(rng: np.random.Generator, low: float, high: float) -> float:
    """One number drawn uniformly from [low, high) as a Python float."""
    return float(rng.uniform(low, high))
