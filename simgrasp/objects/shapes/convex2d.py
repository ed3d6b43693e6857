"""Approximate convex partition of 2D outlines (a polygon, possibly with holes)."""

from __future__ import annotations

import shapely
from shapely.geometry import Polygon


def convex_partition(polygon: Polygon, tolerance_m: float) -> list[Polygon]:
    """Split ``polygon`` into convex pieces that together cover it.

    The outline is first simplified by ``tolerance_m`` (so every piece's vertex lies within
    that distance of the true outline), triangulated with a constrained Delaunay
    triangulation, and adjacent pieces are merged greedily (the least concave merge first)
    while the merged piece's convex hull stays within ``tolerance_m`` of the merged piece.
    Each returned piece is therefore the convex hull of a region of the outline and sticks
    out of it by at most ~``tolerance_m`` [m].
    """
    simplified = polygon.simplify(tolerance_m, preserve_topology=True)
    pieces: list[Polygon] = [
        t for t in shapely.constrained_delaunay_triangles(simplified).geoms if t.area > 0.0
    ]
    cache: dict[tuple[int, int], float] = {}
    alive = dict(enumerate(pieces))
    next_id = len(pieces)

    def concavity(a: int, b: int) -> float:
        key = (min(a, b), max(a, b))
        if key not in cache:
            pa, pb = alive[a], alive[b]
            shared = pa.boundary.intersection(pb.boundary).length
            if shared <= 1e-12:
                cache[key] = float("inf")
            else:
                merged = pa.union(pb)
                hull = merged.convex_hull
                cache[key] = shapely.hausdorff_distance(hull, merged, densify=0.25)
        return cache[key]

    while True:
        keys = list(alive)
        best: tuple[float, int, int] | None = None
        for i, a in enumerate(keys):
            for b in keys[i + 1 :]:
                if not alive[a].envelope.intersects(alive[b].envelope):
                    continue
                c = concavity(a, b)
                if c <= tolerance_m and (best is None or c < best[0]):
                    best = (c, a, b)
        if best is None:
            break
        _, a, b = best
        merged = alive.pop(a).union(alive.pop(b))
        alive[next_id] = merged
        next_id += 1
    return [alive[k].convex_hull for k in sorted(alive)]
