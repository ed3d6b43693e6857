"""Containers: revolved vessels (cup, bowl, glass) and composites of boxes (box, ice cube tray)
or a rounded hull (spectacle case)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simgrasp.objects.generators.registry import ObjectGenerator, register, vary
from simgrasp.objects.shapes import Solid, box_solid, convex_solid, revolve, sweep, union


@dataclass(frozen=True)
class BoxParams:
    """A closed cardboard box lying on its largest face. Sizes [m]; ``spread`` is the
    relative random variation."""

    extents_m: tuple[float, float, float] = (0.12, 0.07, 0.05)
    spread: float = 0.08


def box(rng: np.random.Generator, p: BoxParams) -> Solid:
    """An axis-aligned box."""
    return box_solid([vary(rng, e, p.spread) for e in p.extents_m], (0.0, 0.0, 0.0))


@dataclass(frozen=True)
class VesselParams:
    """An open vessel standing on its base: a cup, a glass.

    Attributes:
        base_diameter_m, rim_diameter_m, height_m: outer sizes [m].
        wall_m, bottom_m: wall and bottom thickness [m].
        handle: True adds a mug handle on the +x side.
        spread: relative random variation of every size of an instance.
    """

    base_diameter_m: float
    rim_diameter_m: float
    height_m: float
    wall_m: float
    bottom_m: float
    handle: bool = False
    spread: float = 0.05


def vessel(rng: np.random.Generator, p: VesselParams) -> Solid:
    """A straight or tapered wall on a flat bottom, revolved; optionally a swept handle."""
    rb = vary(rng, p.base_diameter_m, p.spread) / 2.0
    rt = vary(rng, p.rim_diameter_m, p.spread) / 2.0
    h = vary(rng, p.height_m, p.spread)
    wall, bottom = p.wall_m, p.bottom_m
    inner_base = rb + (rt - rb) * bottom / h - wall
    profile = np.array(
        [
            (0.0, 0.0),
            (rb - 0.002, 0.0),
            (rb, 0.002),
            (rt, h),
            (rt - wall, h),
            (inner_base, bottom),
            (0.0, bottom),
        ]
    )
    body = revolve(profile, collision_sectors=12)
    if not p.handle:
        return body
    t = np.linspace(-0.5 * np.pi, 0.5 * np.pi, 16)
    reach, half_span, z_mid = 0.028, 0.33 * h, 0.52 * h
    r_wall = (rb + rt) / 2.0 - wall / 2.0
    path = np.column_stack(
        [r_wall + reach * np.cos(t), np.zeros_like(t), z_mid + half_span * np.sin(t)]
    )
    ring = np.linspace(0.0, 2.0 * np.pi, 12, endpoint=False)
    section = np.column_stack([0.007 * np.cos(ring), 0.0045 * np.sin(ring)])  # (u=y, v)
    handle = sweep(section, path, up=(0.0, 1.0, 0.0), collision_segments=5)
    return union([body, handle])


@dataclass(frozen=True)
class BowlParams:
    """A round bowl. Sizes [m]; ``spread`` is the relative random variation."""

    rim_diameter_m: float = 0.15
    height_m: float = 0.062
    wall_m: float = 0.004
    spread: float = 0.05


def bowl(rng: np.random.Generator, p: BowlParams) -> Solid:
    """Elliptical inner and outer walls on a flat foot, revolved."""
    ro = vary(rng, p.rim_diameter_m, p.spread) / 2.0
    h = vary(rng, p.height_m, p.spread)
    ri = ro - p.wall_m
    ao, bo = ro, h + 0.006  # outer ellipse centred at (0, h); truncated at z = 0
    ai, bi = ri, h - 0.008  # inner ellipse; 8 mm of bottom below its pole
    phi_base = np.arccos(h / bo)
    phi_o = np.linspace(phi_base, np.pi / 2.0, 14)
    phi_i = np.linspace(np.pi / 2.0, 0.0, 14)
    outer = np.column_stack([ao * np.sin(phi_o), h - bo * np.cos(phi_o)])
    inner = np.column_stack([ai * np.sin(phi_i), h - bi * np.cos(phi_i)])
    profile = np.vstack([[(0.0, 0.0)], outer, inner])
    return revolve(profile, collision_sectors=10, tolerance_m=0.0025)


@dataclass(frozen=True)
class TrayParams:
    """An ice cube tray: a grid of open cells. Sizes [m]; ``spread`` is the relative
    variation of the cell size."""

    rows: int = 2
    columns: int = 6
    cell_m: float = 0.032
    height_m: float = 0.032
    wall_m: float = 0.003
    divider_m: float = 0.002
    bottom_m: float = 0.003
    spread: float = 0.05


def ice_cube_tray(rng: np.random.Generator, p: TrayParams) -> Solid:
    """A bottom plate, four outer walls and the cell dividers, each a box."""
    cell = vary(rng, p.cell_m, p.spread)
    h = vary(rng, p.height_m, p.spread)
    lx = p.columns * cell + (p.columns - 1) * p.divider_m + 2 * p.wall_m
    ly = p.rows * cell + (p.rows - 1) * p.divider_m + 2 * p.wall_m
    parts = [box_solid((lx, ly, p.bottom_m), (0.0, 0.0, p.bottom_m / 2))]
    for side in (-1.0, 1.0):
        parts.append(box_solid((lx, p.wall_m, h), (0.0, side * (ly - p.wall_m) / 2, h / 2)))
        parts.append(box_solid((p.wall_m, ly, h), (side * (lx - p.wall_m) / 2, 0.0, h / 2)))
    pitch = cell + p.divider_m
    divider_h = 0.85 * h
    for i in range(1, p.columns):
        x = -lx / 2 + p.wall_m + i * pitch - p.divider_m / 2
        parts.append(box_solid((p.divider_m, ly, divider_h), (x, 0.0, divider_h / 2)))
    for j in range(1, p.rows):
        y = -ly / 2 + p.wall_m + j * pitch - p.divider_m / 2
        parts.append(box_solid((lx, p.divider_m, divider_h), (0.0, y, divider_h / 2)))
    return union(parts)


@dataclass(frozen=True)
class CaseParams:
    """A closed spectacle case lying flat. Sizes [m]; ``spread`` is the relative variation."""

    length_m: float = 0.158
    width_m: float = 0.062
    height_m: float = 0.038
    spread: float = 0.05


def spectacle_case(rng: np.random.Generator, p: CaseParams) -> Solid:
    """The hull of stacked superellipses, rounded at top and bottom (convex: one part)."""
    a = vary(rng, p.length_m, p.spread) / 2.0
    b = vary(rng, p.width_m, p.spread) / 2.0
    h = vary(rng, p.height_m, p.spread)
    t = np.linspace(0.0, 2.0 * np.pi, 48, endpoint=False)
    c, s = np.cos(t), np.sin(t)
    outline = np.column_stack(
        [a * np.sign(c) * np.abs(c) ** 0.5, b * np.sign(s) * np.abs(s) ** 0.7]
    )  # (48, 2) stadium-like superellipse
    levels = np.linspace(-1.0, 1.0, 9)
    shrink = 0.72 + 0.28 * (1.0 - np.abs(levels) ** 3) ** (1.0 / 3.0)  # (9,)
    points = [
        np.column_stack([outline * k, np.full(len(outline), h * (u + 1.0) / 2.0)])
        for u, k in zip(levels, shrink, strict=True)
    ]
    return convex_solid(np.vstack(points))


register(
    ObjectGenerator(
        name="colorful_box",
        category="containers",
        split="familiar",
        make=box,
        default_params=BoxParams(),
        density_kg_m3=300.0,
        material="cardboard",
        rgba=(0.10, 0.65, 0.55, 1.0),
    )
)
register(
    ObjectGenerator(
        name="cup",
        category="containers",
        split="familiar",
        make=vessel,
        default_params=VesselParams(0.072, 0.080, 0.095, 0.005, 0.007, handle=True),
        density_kg_m3=2300.0,
        material="ceramic",
        rgba=(0.95, 0.95, 0.92, 1.0),
    )
)
register(
    ObjectGenerator(
        name="bowl",
        category="containers",
        split="familiar",
        make=bowl,
        default_params=BowlParams(),
        density_kg_m3=1600.0,
        material="ceramic",
        rgba=(0.35, 0.55, 0.80, 1.0),
    )
)
register(
    ObjectGenerator(
        name="ice_cube_tray",
        category="containers",
        split="unseen",
        make=ice_cube_tray,
        default_params=TrayParams(),
        density_kg_m3=1000.0,
        material="plastic",
        rgba=(0.55, 0.80, 0.95, 1.0),
    )
)
register(
    ObjectGenerator(
        name="spectacle_case",
        category="containers",
        split="unseen",
        make=spectacle_case,
        default_params=CaseParams(),
        density_kg_m3=250.0,
        material="plastic",
        rgba=(0.30, 0.20, 0.15, 1.0),
    )
)
register(
    ObjectGenerator(
        name="glass",
        category="containers",
        split="unseen",
        make=vessel,
        default_params=VesselParams(0.060, 0.072, 0.11, 0.003, 0.010),
        density_kg_m3=2500.0,
        material="glass",
        rgba=(0.85, 0.92, 0.95, 0.3),
        transparent=True,
    )
)
