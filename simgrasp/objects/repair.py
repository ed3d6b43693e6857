"""Repair before refusal: the common defects of scanned and exported meshes, fixed when the
fix is small.

:func:`repair_mesh` takes a mesh as read from a file (vertices not merged) and, in order:

1. merges duplicate vertices (an OBJ writes a vertex once per face or per UV seam) and drops
   repeated and zero-area triangles;
2. removes disconnected specks: pieces holding less than ``speck_area_fraction`` of the
   surface (scanner noise, floating fragments); two or more larger pieces are refused (a
   file is one object);
3. makes the triangles' winding consistent and their normals point outwards (inverted
   normals give a negative volume and an inside-out collision shape);
4. closes holes and open edges, first with ``trimesh.repair.fill_holes`` (a hole bounded by
   a simple loop), else with MeshFix (``pymeshfix``), and accepts the closed mesh only if
   its volume and area changed by at most ``max_volume_change`` and ``max_area_change``.

The volume of a mesh with holes is estimated as the signed volume of the tetrahedra its
triangles span with its vertex centroid (a small hole then costs about its cap's volume).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh


@dataclass(frozen=True)
class RepairLimits:
    """How large a repair may be.

    Attributes:
        speck_area_fraction: a disconnected piece with less of the surface area than this is
            a speck and removed.
        max_volume_change: closing holes may change the volume by at most this fraction.
        max_area_change: closing holes may add at most this fraction of the surface area.
    """

    speck_area_fraction: float = 0.02
    max_volume_change: float = 0.05
    max_area_change: float = 0.05


@dataclass(frozen=True)
class RepairResult:
    """A repaired mesh, or why it cannot be used.

    Attributes:
        mesh: the watertight, outward-facing mesh (None when refused).
        actions: one phrase per repair made, e.g. ``"removed 2 specks (0.3% of the area)"``.
        volume_change: (repaired - original) / repaired volume, 0 when no hole was closed.
        refusal: why the mesh is refused, as a warning's words (None when usable).
    """

    mesh: trimesh.Trimesh | None
    actions: tuple[str, ...]
    volume_change: float
    refusal: str | None = None


def repair_mesh(raw: trimesh.Trimesh, limits: RepairLimits = RepairLimits()) -> RepairResult:
    """``raw`` merged, despeckled, turned outward and closed (see the module docstring)."""
    actions: list[str] = []
    mesh = trimesh.Trimesh(np.asarray(raw.vertices), np.asarray(raw.faces), process=True)
    merged = len(raw.vertices) - len(mesh.vertices)
    if merged:
        actions.append(f"merged {merged} duplicate vertices")
    dropped = _drop_bad_faces(mesh)
    if dropped:
        actions.append(f"dropped {dropped} repeated or zero-area triangles")
    if len(mesh.faces) == 0:
        return RepairResult(None, tuple(actions), 0.0, "it has no triangles")
    mesh, speck_note, refusal = _without_specks(mesh, limits.speck_area_fraction)
    if refusal is not None:
        return RepairResult(None, tuple(actions), 0.0, refusal)
    if speck_note:
        actions.append(speck_note)
    if mesh.is_watertight:
        note = _turn_outward(mesh)
        return RepairResult(mesh, tuple(actions + ([note] if note else [])), 0.0)
    return _closed(mesh, actions, limits)


def _drop_bad_faces(mesh: trimesh.Trimesh) -> int:
    """Remove repeated and zero-area triangles in place; how many were removed."""
    before = len(mesh.faces)
    keep = np.zeros(before, dtype=bool)
    keep[mesh.unique_faces()] = True
    keep &= mesh.nondegenerate_faces()
    if not keep.all():
        mesh.update_faces(keep)
        mesh.remove_unreferenced_vertices()
    return before - len(mesh.faces)


def _without_specks(
    mesh: trimesh.Trimesh, speck_area_fraction: float
) -> tuple[trimesh.Trimesh, str | None, str | None]:
    """``mesh`` without its specks, a note of what was removed, and a refusal if it is
    several objects."""
    pieces = mesh.split(only_watertight=False)
    if len(pieces) <= 1:
        return mesh, None, None
    areas = np.array([p.area for p in pieces])
    total_m2 = float(areas.sum())
    large = areas >= speck_area_fraction * total_m2
    if large.sum() > 1:
        shares = ", ".join(f"{100 * a / total_m2:.0f}%" for a in sorted(areas[large])[::-1][:3])
        return (
            mesh,
            None,
            (
                f"it is {int(large.sum())} separate bodies (of the surface: {shares}); "
                "put each object in a file of its own"
            ),
        )
    speck_share = 1.0 - float(areas[large].sum()) / total_m2
    kept = pieces[int(np.argmax(areas))]
    note = f"removed {len(pieces) - 1} disconnected specks ({100 * speck_share:.1f}% of the area)"
    return kept, note, None


def _turn_outward(mesh: trimesh.Trimesh) -> str | None:
    """Make a watertight mesh's winding consistent and outward in place; a note if it was
    not."""
    before = np.asarray(mesh.faces).copy()
    trimesh.repair.fix_normals(mesh)
    if mesh.volume < 0:
        mesh.invert()
    flipped = int(np.any(np.asarray(mesh.faces) != before, axis=1).sum())
    if flipped == 0:
        return None
    if flipped == len(before):
        return "turned its inverted normals outward"
    return f"flipped {flipped} inverted triangles"


def _closed(mesh: trimesh.Trimesh, actions: list[str], limits: RepairLimits) -> RepairResult:
    """The mesh with its holes closed, if closing them is a small change."""
    trimesh.repair.fix_winding(mesh)
    open_volume_m3 = _centroid_volume_m3(mesh)
    open_area_m2 = float(mesh.area)
    open_edges = _open_edge_count(mesh)
    closed, tool = _fill_holes(mesh)
    if closed is None:
        return RepairResult(None, tuple(actions), 0.0, (
            f"the mesh is not watertight ({open_edges} open edges) and MeshFix could not "
            "close it; close it (e.g. in MeshLab) and try again"
        ))  # fmt: skip
    _turn_outward(closed)
    volume_change = (float(closed.volume) - abs(open_volume_m3)) / float(closed.volume)
    area_change = (float(closed.area) - open_area_m2) / open_area_m2
    change = f"volume {100 * volume_change:+.1f}%, area {100 * area_change:+.1f}%"
    if abs(volume_change) > limits.max_volume_change or abs(area_change) > limits.max_area_change:
        return RepairResult(None, tuple(actions), volume_change, (
            f"the mesh is not watertight ({open_edges} open edges) and closing it is no small "
            f"repair ({change} with {tool}; at most {100 * limits.max_volume_change:g}% and "
            f"{100 * limits.max_area_change:g}%); close it (e.g. in MeshLab) and try again"
        ))  # fmt: skip
    actions.append(f"closed {open_edges} open edges with {tool} ({change})")
    return RepairResult(closed, tuple(actions), volume_change)


def _fill_holes(mesh: trimesh.Trimesh) -> tuple[trimesh.Trimesh | None, str]:
    """A watertight copy of ``mesh`` and the tool that closed it (None if neither did)."""
    filled = mesh.copy()
    trimesh.repair.fill_holes(filled)
    if filled.is_watertight and filled.is_winding_consistent:
        return filled, "trimesh.repair.fill_holes"
    import pymeshfix  # imported where used: only a mesh with holes needs it

    fixer = pymeshfix.MeshFix(np.asarray(mesh.vertices), np.asarray(mesh.faces))
    fixer.repair(joincomp=False, remove_smallest_components=True)
    fixed = trimesh.Trimesh(fixer.points, fixer.faces, process=True)
    if len(fixed.faces) and fixed.is_watertight and fixed.is_winding_consistent:
        return fixed, "MeshFix"
    return None, "MeshFix"


def _open_edge_count(mesh: trimesh.Trimesh) -> int:
    """Edges used by exactly one triangle."""
    counts = np.bincount(mesh.edges_unique_inverse, minlength=len(mesh.edges_unique))
    return int((counts == 1).sum())


def _centroid_volume_m3(mesh: trimesh.Trimesh) -> float:
    """The signed volume of the tetrahedra each triangle spans with the vertex centroid
    [m^3]: the volume of a closed mesh, about it for one with small holes."""
    corners = np.asarray(mesh.triangles) - np.asarray(mesh.vertices).mean(axis=0)  # (F, 3, 3)
    spans = np.einsum("ij,ij->i", corners[:, 0], np.cross(corners[:, 1], corners[:, 2]))  # (F,)
    return float(spans.sum() / 6.0)
