"""Tools: extruded outlines (scissors, wrench, pliers), turned handles (screwdriver,
electroprobe) and a revolved ring (tape)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from shapely import affinity
from shapely.geometry import LineString, Point, Polygon
from shapely.ops import unary_union
from trimesh.transformations import rotation_matrix

from simgrasp.objects.generators.registry import ObjectGenerator, register, vary
from simgrasp.objects.shapes import Solid, box_solid, extrude, revolve, union


def _ellipse(centre_xy_m: tuple[float, float], a_m: float, b_m: float) -> Polygon:
    """An ellipse with semi-axes ``a_m`` (x) and ``b_m`` (y) [m]."""
    return affinity.scale(Point(centre_xy_m).buffer(1.0, quad_segs=12), a_m, b_m)


def _bar(points_xy_m: list[tuple[float, float]], width_m: float) -> Polygon:
    """A round-ended bar of ``width_m`` along a polyline [m]."""
    return LineString(points_xy_m).buffer(width_m / 2.0, quad_segs=6)


def _lay_along_x(solid: Solid) -> Solid:
    """Turn a solid of revolution built along z to lie along x."""
    return solid.transformed(rotation_matrix(np.pi / 2.0, [0.0, 1.0, 0.0]))


@dataclass(frozen=True)
class ScissorsParams:
    """Closed scissors lying flat. Sizes [m]; ``spread`` is the relative random variation."""

    blade_length_m: float = 0.10
    blade_width_m: float = 0.017
    ring_outer_m: float = 0.040
    ring_wall_m: float = 0.0055
    blade_thickness_m: float = 0.005
    handle_thickness_m: float = 0.009
    spread: float = 0.06


def scissors(rng: np.random.Generator, p: ScissorsParams) -> Solid:
    """A pointed blade, a pivot and two finger rings (thicker than the blade), extruded."""
    blade_len = vary(rng, p.blade_length_m, p.spread)
    blade_w = vary(rng, p.blade_width_m, p.spread)
    ring_a = vary(rng, p.ring_outer_m, p.spread) / 2.0
    ring_b = 0.8 * ring_a
    wall = vary(rng, p.ring_wall_m, p.spread)
    blade = Polygon(
        [(0.0, -blade_w / 2), (blade_len, -0.0015), (blade_len + 0.003, 0.0), (0.0, blade_w / 2)]
    ).union(Point(0.0, 0.0).buffer(blade_w / 2 + 0.002, quad_segs=8))
    rings = []
    for side in (-1.0, 1.0):
        centre = (-0.045 - ring_a, side * (ring_b + 0.002))
        outer, inner = (
            _ellipse(centre, ring_a, ring_b),
            _ellipse(centre, ring_a - wall, ring_b - wall),
        )
        shank = _bar([(0.0, 0.0), (centre[0] + ring_a * 0.7, centre[1] * 0.6)], 0.011)
        rings.append(unary_union([outer, shank]).difference(inner))
    handles = unary_union(rings).difference(blade.buffer(0.0005))
    return union(
        [
            extrude(blade, vary(rng, p.blade_thickness_m, p.spread)),
            extrude(handles, vary(rng, p.handle_thickness_m, p.spread)),
        ]
    )


@dataclass(frozen=True)
class TurnedToolParams:
    """A tool with a turned (polygonal) handle and a thin shaft, lying along x.

    Attributes:
        handle_length_m, handle_diameter_m: the grip [m].
        shaft_length_m, shaft_diameter_m: the metal shaft or probe [m].
        sides: flats of the handle's cross-section (a polygon keeps it from rolling).
        clip: True adds a pocket clip on top (a test pen).
        spread: relative random variation of every size of an instance.
    """

    handle_length_m: float
    handle_diameter_m: float
    shaft_length_m: float
    shaft_diameter_m: float
    sides: int = 8
    clip: bool = False
    spread: float = 0.06


def turned_tool(rng: np.random.Generator, p: TurnedToolParams) -> Solid:
    """A screwdriver or an electroprobe: revolved handle and shaft, laid on a flat."""
    hl, hr = vary(rng, p.handle_length_m, p.spread), vary(rng, p.handle_diameter_m, p.spread) / 2
    sl, sr = vary(rng, p.shaft_length_m, p.spread), vary(rng, p.shaft_diameter_m, p.spread) / 2
    profile = np.array(
        [
            (0.0, 0.0),
            (0.8 * hr, 0.0),
            (hr, 0.12 * hl),
            (hr, 0.85 * hl),
            (0.7 * hr, hl),
            (sr, hl),
            (sr, hl + sl),
            (0.4 * sr, hl + sl + 2.0 * sr),
            (0.0, hl + sl + 2.0 * sr),
        ]
    )
    body = revolve(profile, sections=p.sides)
    # Roll half a side so a flat faces down, then lay the axis along x.
    solid = _lay_along_x(body.transformed(rotation_matrix(np.pi / p.sides, [0.0, 0.0, 1.0])))
    if not p.clip:
        return solid
    apothem = hr * np.cos(np.pi / p.sides)
    clip = box_solid((0.45 * hl, 0.003, 0.004), (0.5 * hl, 0.0, apothem + 0.0015))
    return union([solid, clip])


@dataclass(frozen=True)
class TapeParams:
    """A roll of tape lying flat. Sizes [m]; ``spread`` is the relative random variation."""

    outer_diameter_m: float = 0.092
    core_diameter_m: float = 0.076
    width_m: float = 0.025
    spread: float = 0.05


def tape(rng: np.random.Generator, p: TapeParams) -> Solid:
    """A ring: a rectangle in (r, z) revolved about z."""
    ro = vary(rng, p.outer_diameter_m, p.spread) / 2.0
    ri = min(vary(rng, p.core_diameter_m, p.spread) / 2.0, ro - 0.004)
    h = vary(rng, p.width_m, p.spread)
    return revolve(np.array([(ri, 0.0), (ro, 0.0), (ro, h), (ri, h)]), collision_sectors=14)


@dataclass(frozen=True)
class WrenchParams:
    """A combination wrench lying flat. Sizes [m]; ``spread`` is the relative variation."""

    length_m: float = 0.17
    shaft_width_m: float = 0.014
    jaw_gap_m: float = 0.013
    thickness_m: float = 0.007
    spread: float = 0.06


def wrench(rng: np.random.Generator, p: WrenchParams) -> Solid:
    """An open-end head, a shaft and a ring end, extruded."""
    length = vary(rng, p.length_m, p.spread)
    w = vary(rng, p.shaft_width_m, p.spread)
    gap = vary(rng, p.jaw_gap_m, p.spread)
    half = length / 2.0
    head_r, ring_r = 1.35 * gap, 1.1 * gap
    open_centre, ring_centre = (half - head_r, 0.0), (-half + ring_r, 0.0)
    slot = affinity.rotate(
        _bar([(open_centre[0], 0.0), (open_centre[0] + 3 * head_r, 0.0)], gap),
        15.0,
        origin=open_centre,
    )
    outline = (
        unary_union(
            [
                _bar([open_centre, ring_centre], w),
                Point(open_centre).buffer(head_r, quad_segs=10),
                Point(ring_centre).buffer(ring_r, quad_segs=10),
            ]
        )
        .difference(slot)
        .difference(Point(ring_centre).buffer(0.6 * gap, quad_segs=8))
    )
    return extrude(outline, vary(rng, p.thickness_m, p.spread))


@dataclass(frozen=True)
class PliersParams:
    """Closed combination pliers lying flat. Sizes [m]; ``spread`` is the relative variation."""

    jaw_length_m: float = 0.06
    handle_length_m: float = 0.12
    handle_width_m: float = 0.015
    handle_spread_m: float = 0.055
    thickness_m: float = 0.011
    spread: float = 0.06


def pliers(rng: np.random.Generator, p: PliersParams) -> Solid:
    """Tapered jaws, a round joint and two diverging handles, extruded."""
    jaw = vary(rng, p.jaw_length_m, p.spread)
    hl = vary(rng, p.handle_length_m, p.spread)
    hw = vary(rng, p.handle_width_m, p.spread)
    open_y = vary(rng, p.handle_spread_m, p.spread) / 2.0
    outline = unary_union(
        [
            Polygon([(0.0, -0.011), (jaw, -0.003), (jaw, 0.003), (0.0, 0.011)]),
            Point(0.0, 0.0).buffer(0.013, quad_segs=10),
            _bar([(0.0, -0.004), (-0.3 * hl, -0.45 * open_y), (-hl, -open_y)], hw),
            _bar([(0.0, 0.004), (-0.3 * hl, 0.45 * open_y), (-hl, open_y)], hw),
        ]
    )
    return extrude(outline, vary(rng, p.thickness_m, p.spread), tolerance_m=0.0015)


register(
    ObjectGenerator(
        name="scissors",
        category="tools",
        split="familiar",
        make=scissors,
        default_params=ScissorsParams(),
        density_kg_m3=2500.0,
        material="metal",
        rgba=(0.15, 0.35, 0.85, 1.0),
    )
)
register(
    ObjectGenerator(
        name="screwdriver",
        category="tools",
        split="familiar",
        make=turned_tool,
        default_params=TurnedToolParams(0.10, 0.030, 0.10, 0.006),
        density_kg_m3=1100.0,
        material="plastic",
        rgba=(0.90, 0.20, 0.15, 1.0),
    )
)
register(
    ObjectGenerator(
        name="tape",
        category="tools",
        split="familiar",
        make=tape,
        default_params=TapeParams(),
        density_kg_m3=1200.0,
        material="plastic",
        rgba=(0.92, 0.88, 0.70, 1.0),
    )
)
register(
    ObjectGenerator(
        name="wrench",
        category="tools",
        split="unseen",
        make=wrench,
        default_params=WrenchParams(),
        density_kg_m3=7800.0,
        material="metal",
        rgba=(0.70, 0.72, 0.75, 1.0),
    )
)
register(
    ObjectGenerator(
        name="pliers",
        category="tools",
        split="unseen",
        make=pliers,
        default_params=PliersParams(),
        density_kg_m3=4000.0,
        material="metal",
        rgba=(0.85, 0.15, 0.20, 1.0),
    )
)
register(
    ObjectGenerator(
        name="electroprobe",
        category="tools",
        split="unseen",
        make=turned_tool,
        default_params=TurnedToolParams(0.12, 0.014, 0.035, 0.003, sides=8, clip=True),
        density_kg_m3=1100.0,
        material="plastic",
        rgba=(0.95, 0.80, 0.10, 1.0),
    )
)
