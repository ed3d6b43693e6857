"""Thin-walled open containers standing on their base: round ones (bowls, pans, pots,
dishes) revolved from a thin profile, and rectangular trays and lidless boxes (optionally
with flared walls and dividers) built from mitred slabs.

Design frame: the container's axis (round) or centre (tray) on the z axis, its base on z = 0,
its opening up; metres and radians. A wall's *horizontal* thickness (in any horizontal
section) is ``wall_m`` at every height between the floor and the rim.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from shapely.geometry import Polygon

from simgrasp.objects.generators.training_shapes.pieces import uniform
from simgrasp.objects.shapes import (
    Solid,
    box_solid,
    convex_partition,
    convex_solid,
    revolve,
    union,
)

#: Wall thickness range of every container [m].
WALL_RANGE_M = (0.002, 0.005)
#: Largest footprint side of a drawn container, lip and tabs included [m].
MAX_SIDE_M = 0.21
#: Steepest slope of a round container's wall from the vertical [rad].
_MAX_WALL_SLOPE_RAD = np.deg2rad(50.0)
#: Most profile points along a round wall.
_WALL_POINTS = 7
#: Sagitta of a collision sector of a round wall [m]: sets the number of sectors ...
_SECTOR_SAGITTA_M = 0.0015
#: ... within this range, and so that the wall has at most _MAX_WALL_PARTS convex parts.
_SECTORS = (12, 20)
_MAX_WALL_PARTS = 48
#: How far a round container's convex parts may stray from its profile [m].
_PROFILE_TOLERANCE_M = 0.0012


@dataclass(frozen=True)
class RoundContainerParams:
    """A round container: its outer wall's radius grows from ``base_radius_m`` at z = 0 to
    ``rim_radius_m`` at ``height_m`` along ``r(u) = rb + (rt - rb) (u + bulge u (1 - u))``,
    ``u = z / height``; the inner wall is the outer one moved in by ``wall_m``.

    Attributes:
        shape: ``"round"``.
        base_radius_m, rim_radius_m, height_m: outer sizes [m].
        wall_m: horizontal wall thickness [m], in :data:`WALL_RANGE_M`.
        bottom_m: floor thickness [m].
        bulge: 0 for a straight (conical) wall, up to ~0.8 for a bowl-like curve.
        foot_m: height of a foot ring under the floor (the base is an annulus), 0 for a flat
            base [m].
        lip_m: width of a flat flange out from the rim, 0 for none [m].
        lip_thickness_m: the flange's thickness, 0 without one [m].
        tab_m: how far two opposite handle tabs (+-x) reach beyond the rim and lip, 0 for
            none [m].
        sections: angular segments of the visual mesh.
    """

    shape: str
    base_radius_m: float
    rim_radius_m: float
    height_m: float
    wall_m: float
    bottom_m: float
    bulge: float
    foot_m: float
    lip_m: float
    lip_thickness_m: float
    tab_m: float
    sections: int

    def outer_radius_m(self, z_m: float) -> float:
        """The outer wall's radius at height ``z_m`` [m]."""
        u = z_m / self.height_m
        spread = self.rim_radius_m - self.base_radius_m
        return self.base_radius_m + spread * (u + self.bulge * u * (1.0 - u))


@dataclass(frozen=True)
class TrayContainerParams:
    """A rectangular tray or lidless box, its walls flared out by ``flare_rad``.

    Attributes:
        shape: ``"tray"``.
        length_m, width_m: outer sizes at the base along x and y [m].
        height_m: wall height [m].
        wall_m: horizontal wall thickness [m], in :data:`WALL_RANGE_M`.
        bottom_m: floor thickness [m].
        flare_rad: the walls' slope out from the vertical [rad].
        dividers_x, dividers_y: positions of dividers across x (walls parallel to y) and
            across y, as fractions of the inner length or width; never at the centre.
        divider_m: divider thickness [m].
        divider_height_m: divider height [m].
        lip_m: width of a flat flange round the rim, 0 for none [m].
        lip_thickness_m: the flange's thickness, 0 without one [m].
        tab_m: how far two handle tabs at the +-x ends reach beyond the rim and lip, 0 for
            none [m].
    """

    shape: str
    length_m: float
    width_m: float
    height_m: float
    wall_m: float
    bottom_m: float
    flare_rad: float
    dividers_x: tuple[float, ...]
    dividers_y: tuple[float, ...]
    divider_m: float
    divider_height_m: float
    lip_m: float
    lip_thickness_m: float
    tab_m: float


RimContainerParams = RoundContainerParams | TrayContainerParams


def _draw_rim_extras(rng: np.random.Generator) -> tuple[float, float, float]:
    """(lip width, lip thickness, tab length) [m]: a lip, tabs, both or neither."""
    lip = uniform(rng, 0.003, 0.008) if rng.random() < 0.4 else 0.0
    lip_thickness = uniform(rng, 0.002, 0.004) if lip > 0.0 else 0.0
    tab = uniform(rng, 0.012, 0.025) if rng.random() < 0.3 else 0.0
    return lip, lip_thickness, tab


def draw_round_container(rng: np.random.Generator) -> RoundContainerParams:
    """A random round container (a dish, a bowl, a pan, a pot, a jar)."""
    lip, lip_t, tab = _draw_rim_extras(rng)
    foot = uniform(rng, 0.003, 0.007) if rng.random() < 0.35 else 0.0
    bottom = uniform(rng, 0.002, 0.006)
    rim = uniform(rng, 0.025, 0.5 * MAX_SIDE_M - lip - tab)
    lowest = foot + bottom + lip_t + 0.008  # leaves a plain wall between floor and lip
    # At most 0.8 diameters tall: a taller one would rather lie on its side.
    height = uniform(rng, max(0.015, lowest), max(min(0.10, 1.6 * rim), lowest + 0.005))
    flare = float(np.deg2rad(rng.uniform(-8.0, 32.0)))
    # The taller the container, the wider its base must stay (a tall cone would tip).
    narrowest = rim * (0.55 + 0.35 * min(1.0, height / rim))
    base = float(np.clip(rim - height * np.tan(flare), narrowest, 0.5 * MAX_SIDE_M))
    slope = (rim - base) / height
    bulge = uniform(rng, 0.0, 0.8)
    if slope > 0.0:  # keep the steepest part of the wall within _MAX_WALL_SLOPE_RAD
        bulge = float(np.clip(np.tan(_MAX_WALL_SLOPE_RAD) / slope - 1.0, 0.0, bulge))
    return RoundContainerParams(
        shape="round",
        base_radius_m=base,
        rim_radius_m=rim,
        height_m=height,
        wall_m=uniform(rng, *WALL_RANGE_M),
        bottom_m=bottom,
        bulge=bulge,
        foot_m=foot,
        lip_m=lip,
        lip_thickness_m=lip_t,
        tab_m=tab,
        sections=int(rng.choice([32, 48, 64])),
    )


def _draw_dividers(rng: np.random.Generator, most: int) -> tuple[float, ...]:
    """0 to ``most`` (<= 2) divider positions, as fractions, kept off the centre."""
    count = int(rng.integers(0, most + 1))
    if count == 1:
        fraction = uniform(rng, 0.25, 0.4)
        return (fraction if rng.random() < 0.5 else 1.0 - fraction,)
    if count == 2:
        return (uniform(rng, 0.29, 0.37), uniform(rng, 0.63, 0.71))
    return ()


def draw_tray_container(rng: np.random.Generator) -> TrayContainerParams:
    """A random tray or lidless box, with up to three dividers."""
    lip, lip_t, tab = _draw_rim_extras(rng)
    bottom = uniform(rng, 0.002, 0.005)
    top_length = uniform(rng, 0.06, MAX_SIDE_M - 2.0 * (lip + tab))
    top_width = uniform(rng, 0.05, min(top_length, 0.16))
    # At most 0.8 widths tall: a taller one would rather lie on its side.
    lowest = max(0.015, bottom + lip_t + 0.008)
    height = uniform(rng, lowest, max(min(0.09, 0.8 * top_width), lowest + 0.005))
    flare = float(np.deg2rad(rng.uniform(0.0, 18.0))) if rng.random() < 0.6 else 0.0
    grow = 2.0 * height * np.tan(flare)  # the rim is this much longer than the base
    # The taller the box, the less its base may shrink (a tall flared box would tip).
    most_grow = top_width * (0.4 - 0.3 * min(1.0, height / top_width))
    if grow > most_grow:
        grow = most_grow
        flare = float(np.arctan(grow / (2.0 * height)))
    wall = uniform(rng, *WALL_RANGE_M)
    return TrayContainerParams(
        shape="tray",
        length_m=float(top_length - grow),
        width_m=float(top_width - grow),
        height_m=height,
        wall_m=wall,
        bottom_m=bottom,
        flare_rad=flare,
        dividers_x=_draw_dividers(rng, 2),
        dividers_y=_draw_dividers(rng, 1),
        divider_m=uniform(rng, 0.002, 0.004),
        divider_height_m=height * uniform(rng, 0.5, 1.0),
        lip_m=lip,
        lip_thickness_m=lip_t,
        tab_m=tab,
    )


def draw_rim_container(rng: np.random.Generator) -> RimContainerParams:
    """A random thin-walled container: round (60 %) or a tray (40 %)."""
    return draw_round_container(rng) if rng.random() < 0.6 else draw_tray_container(rng)


def round_profile(p: RoundContainerParams) -> np.ndarray:
    """(N, 2) profile ``(r, z)`` [m] of the round container, from the axis at the bottom
    round the outside, the rim and the inside to the axis at the floor's top."""
    floor_top = p.foot_m + p.bottom_m
    rim_top = p.height_m
    outer_top = rim_top - p.lip_thickness_m if p.lip_m > 0.0 else rim_top
    points: list[tuple[float, float]] = []
    if p.foot_m > 0.0:
        foot_inner = p.base_radius_m - max(0.004, 2.0 * p.wall_m)
        points += [(0.0, p.foot_m), (foot_inner, p.foot_m), (foot_inner, 0.0)]
    else:
        points.append((0.0, 0.0))
    points += [(p.outer_radius_m(z), z) for z in np.linspace(0.0, outer_top, _WALL_POINTS)]
    rim = p.outer_radius_m(rim_top)
    if p.lip_m > 0.0:
        points += [(rim + p.lip_m, outer_top), (rim + p.lip_m, rim_top)]
    else:
        points.append((rim, rim_top))
    points += [
        (p.outer_radius_m(z) - p.wall_m, z) for z in np.linspace(rim_top, floor_top, _WALL_POINTS)
    ]
    points.append((0.0, floor_top))
    return np.array([(float(r), float(z)) for r, z in points])


def _collision_sectors(profile_rz_m: np.ndarray, rim_m: float) -> int:
    """Sectors that :func:`revolve` cuts the off-axis pieces of ``profile_rz_m`` into: enough
    for :data:`_SECTOR_SAGITTA_M` at the rim, within :data:`_SECTORS`, and no more than
    :data:`_MAX_WALL_PARTS` parts in all."""
    pieces = convex_partition(Polygon(profile_rz_m), _PROFILE_TOLERANCE_M)
    off_axis = sum(np.asarray(piece.exterior.coords)[:, 0].min() > 1e-6 for piece in pieces)
    needed = int(np.ceil(np.pi / np.arccos(1.0 - _SECTOR_SAGITTA_M / rim_m)))
    low, high = _SECTORS
    return int(np.clip(min(needed, _MAX_WALL_PARTS // max(off_axis, 1)), low, high))


def make_round_container(p: RoundContainerParams) -> Solid:
    """The revolved container, with its tabs, in its design frame."""
    rim = p.outer_radius_m(p.height_m)
    profile = round_profile(p)
    body = revolve(
        profile,
        sections=p.sections,
        collision_sectors=_collision_sectors(profile, rim),
        tolerance_m=_PROFILE_TOLERANCE_M,
    )
    if p.tab_m <= 0.0:
        return body
    thickness = max(p.lip_thickness_m, p.wall_m)
    width = float(np.clip(0.5 * rim, 0.02, 0.04))
    length = p.wall_m + p.lip_m + p.tab_m  # from inside the wall, so the tab joins it
    tabs = [
        box_solid(
            (length, width, thickness),
            (side * (rim - p.wall_m + 0.5 * length), 0.0, p.height_m - 0.5 * thickness),
        )
        for side in (-1.0, 1.0)
    ]
    return union([body, *tabs])


def _half_sizes(p: TrayContainerParams, z_m: float) -> tuple[float, float]:
    """Outer half length and half width of the tray at height ``z_m`` [m]."""
    grow = z_m * np.tan(p.flare_rad)
    return 0.5 * p.length_m + grow, 0.5 * p.width_m + grow


def _tray_wall(p: TrayContainerParams, axis: int, side: float) -> Solid:
    """The wall on the side ``side`` of axis ``axis`` (0: x, 1: y): a slab mitred at the
    corners, its outer face on the tray's outline and its inner face ``wall_m`` in."""
    points = []
    for z in (0.0, p.height_m):
        half = np.array(_half_sizes(p, z))
        for inset in (0.0, p.wall_m):
            h = half - inset
            for end in (-1.0, 1.0):
                point = np.empty(3)
                point[axis] = side * h[axis]
                point[1 - axis] = end * h[1 - axis]
                point[2] = z
                points.append(point)
    return convex_solid(np.array(points))


def _tray_divider(p: TrayContainerParams, axis: int, fraction: float) -> Solid:
    """A divider across axis ``axis`` at ``fraction`` of the inner size, from the floor up
    to ``divider_height_m``, reaching ``0.5 mm`` into the walls."""
    points = []
    for z in (0.0, p.divider_height_m):
        inner = np.array(_half_sizes(p, z)) - p.wall_m
        centre = -inner[axis] + 2.0 * inner[axis] * fraction
        for across in (-1.0, 1.0):
            for end in (-1.0, 1.0):
                point = np.empty(3)
                point[axis] = centre + across * 0.5 * p.divider_m
                point[1 - axis] = end * (inner[1 - axis] + 0.0005)
                point[2] = z
                points.append(point)
    return convex_solid(np.array(points))


def make_tray_container(p: TrayContainerParams) -> Solid:
    """The tray in its design frame: floor, four walls, dividers, lip and tabs."""
    pieces = [box_solid((p.length_m, p.width_m, p.bottom_m), (0.0, 0.0, 0.5 * p.bottom_m))]
    pieces += [_tray_wall(p, axis, side) for axis in (0, 1) for side in (-1.0, 1.0)]
    pieces += [_tray_divider(p, 0, f) for f in p.dividers_x]
    pieces += [_tray_divider(p, 1, f) for f in p.dividers_y]
    top_x, top_y = _half_sizes(p, p.height_m)
    z_mid = p.height_m - 0.5 * p.lip_thickness_m
    if p.lip_m > 0.0:
        ring_x, ring_y = top_x + p.lip_m, top_y + p.lip_m
        band = p.lip_m + p.wall_m  # from the wall's inner face outward
        for side in (-1.0, 1.0):
            pieces.append(
                box_solid(
                    (2.0 * ring_x, band, p.lip_thickness_m),
                    (0.0, side * (ring_y - 0.5 * band), z_mid),
                )
            )
            pieces.append(
                box_solid(
                    (band, 2.0 * ring_y, p.lip_thickness_m),
                    (side * (ring_x - 0.5 * band), 0.0, z_mid),
                )
            )
    if p.tab_m > 0.0:
        tab_t = max(p.lip_thickness_m, p.wall_m)
        width = float(np.clip(0.5 * top_y, 0.02, 0.05))
        length = p.wall_m + p.lip_m + p.tab_m  # from inside the wall, out past the lip
        for side in (-1.0, 1.0):
            centre = (side * (top_x - p.wall_m + 0.5 * length), 0.0, p.height_m - 0.5 * tab_t)
            pieces.append(box_solid((length, width, tab_t), centre))
    return union(pieces)


def make_rim_container(rng: np.random.Generator, p: RimContainerParams) -> Solid:
    """The container in its design frame; ``rng`` is unused (the params hold every choice)."""
    del rng
    if isinstance(p, RoundContainerParams):
        return make_round_container(p)
    return make_tray_container(p)
