"""A solid: a watertight visual mesh together with convex parts whose union follows it."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import trimesh


@dataclass(frozen=True)
class Solid:
    """A closed body in some frame [m].

    Attributes:
        visual: watertight mesh of the body's surface.
        convex_parts: convex meshes whose union approximates ``visual`` from the inside or on
            its surface (their vertices lie on or near the visual surface); a simulator
            collides with these.
    """

    visual: trimesh.Trimesh
    convex_parts: tuple[trimesh.Trimesh, ...]

    def transformed(self, T_new_old: np.ndarray) -> Solid:
        """The same solid with every mesh mapped by the 4x4 transform ``T_new_old``."""
        return Solid(
            visual=self.visual.copy().apply_transform(T_new_old),
            convex_parts=tuple(p.copy().apply_transform(T_new_old) for p in self.convex_parts),
        )

    def translated(self, offset_m: Iterable[float]) -> Solid:
        """The same solid moved by ``offset_m`` (3,) [m]."""
        return self.transformed(trimesh.transformations.translation_matrix(list(offset_m)))


def convex_solid(points_m: np.ndarray) -> Solid:
    """The convex hull of ``points_m`` (N, 3) [m] as a one-part solid."""
    hull = trimesh.convex.convex_hull(np.asarray(points_m, dtype=float))
    return Solid(visual=hull, convex_parts=(hull,))


def box_solid(extents_m: Iterable[float], centre_m: Iterable[float] = (0.0, 0.0, 0.0)) -> Solid:
    """An axis-aligned box with side lengths ``extents_m`` (3,) centred at ``centre_m`` [m]."""
    box = trimesh.creation.box(extents=list(extents_m))
    box.apply_translation(list(centre_m))
    return Solid(visual=box, convex_parts=(box,))


def union(solids: Iterable[Solid]) -> Solid:
    """The boolean union of ``solids``: one watertight visual mesh, all their convex parts."""
    solids = list(solids)
    if len(solids) == 1:
        return solids[0]
    visual = trimesh.boolean.union([s.visual for s in solids], engine="manifold")
    parts = tuple(p for s in solids for p in s.convex_parts)
    return Solid(visual=visual, convex_parts=parts)


def to_object_frame(solid: Solid) -> Solid:
    """Move ``solid`` into the object frame of :class:`~simgrasp.objects.asset.ObjectAsset`.

    The origin goes to the centre of the bounding box footprint and the lowest vertex to
    z = 0; the orientation is kept (z must already be up in the resting pose).
    """
    lo, hi = solid.visual.bounds
    offset = -np.array([(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0, lo[2]])
    return solid.translated(offset)
