"""How far a regenerated mesh is from a committed one, as geometry rather than bytes.

The generators are deterministic on one machine, but not byte for byte across CPUs: where a
mesh has flat regions (a box face, a cut, a coplanar union), the convex-hull and boolean
back ends (qhull, manifold3d) triangulate them differently when their inputs differ in the
last bit, which native code that picks its kernels by CPU can make them do. The surface is
the same; the triangles and their order are not.
So the committed files under ``assets/objects/`` are the benchmark, and a regenerated mesh is
checked against them with the tolerances of :class:`MeshTolerance`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh


@dataclass(frozen=True)
class MeshDeviation:
    """The geometric difference between two meshes of one object (same frame).

    Attributes:
        surface_m: the largest distance from a point sampled on either surface to the other
            surface [m] (a two-sided, sampled Hausdorff distance).
        bounds_m: the largest difference of a bounding-box coordinate [m].
        volume_rel: ``|V_a - V_b| / V_b``.
    """

    surface_m: float
    bounds_m: float
    volume_rel: float


@dataclass(frozen=True)
class MeshTolerance:
    """How close a regenerated mesh must be to the committed one.

    The defaults are about ten times the largest deviation measured between two x86-64 CPUs
    (AMD EPYC with AVX2 against the machine that built the library: 0.71 um surface, 14x
    below the tolerance; 1.3e-6 volume, 7.7x below) and well below anything a simulated
    grasp can feel (the files are rounded to 1 um).
    """

    surface_m: float = 1e-5
    bounds_m: float = 2e-6
    volume_rel: float = 1e-5

    def accepts(self, deviation: MeshDeviation) -> bool:
        """Whether ``deviation`` is within every tolerance."""
        return (
            deviation.surface_m <= self.surface_m
            and deviation.bounds_m <= self.bounds_m
            and deviation.volume_rel <= self.volume_rel
        )


def mesh_deviation(
    mesh_a: trimesh.Trimesh, mesh_b: trimesh.Trimesh, samples: int = 1000, seed: int = 0
) -> MeshDeviation:
    """The :class:`MeshDeviation` of ``mesh_a`` from ``mesh_b``, with ``samples`` points drawn
    uniformly on each surface (seeded, so the figure is repeatable)."""
    points_a, _ = trimesh.sample.sample_surface(mesh_a, samples, seed=seed)
    points_b, _ = trimesh.sample.sample_surface(mesh_b, samples, seed=seed)
    _, a_to_b, _ = trimesh.proximity.closest_point(mesh_b, points_a)
    _, b_to_a, _ = trimesh.proximity.closest_point(mesh_a, points_b)
    return MeshDeviation(
        surface_m=float(max(a_to_b.max(), b_to_a.max())),
        bounds_m=float(np.abs(mesh_a.bounds - mesh_b.bounds).max()),
        volume_rel=float(abs(mesh_a.volume - mesh_b.volume) / abs(mesh_b.volume)),
    )
