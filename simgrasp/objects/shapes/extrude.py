"""Prisms: a 2D outline in the x-y plane extruded along z."""

from __future__ import annotations

import trimesh
from shapely.geometry import Polygon

from simgrasp.objects.shapes.convex2d import convex_partition
from simgrasp.objects.shapes.solid import Solid


def extrude(outline_xy_m: Polygon, height_m: float, *, tolerance_m: float = 0.001) -> Solid:
    """Extrude ``outline_xy_m`` (a polygon in metres, holes allowed) from z = 0 to ``height_m``.

    The convex parts are the outline's convex pieces (see
    :func:`~simgrasp.objects.shapes.convex2d.convex_partition`), each extruded.
    """
    visual = trimesh.creation.extrude_polygon(outline_xy_m, height_m)
    parts = tuple(
        trimesh.creation.extrude_polygon(piece, height_m)
        for piece in convex_partition(outline_xy_m, tolerance_m)
    )
    return Solid(visual=visual, convex_parts=parts)
