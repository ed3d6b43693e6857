"""Others: glasses, stapler, spoon, hand grip trainer, push-up bar and table tennis bat,
each a composite of extruded, revolved, swept and convex pieces."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from shapely import affinity
from shapely.geometry import LineString, Point
from shapely.ops import unary_union
from trimesh.transformations import rotation_matrix

from simgrasp.objects.generators.registry import ObjectGenerator, register, vary
from simgrasp.objects.shapes import Solid, box_solid, convex_solid, extrude, revolve, sweep, union

#: Maps an outline extruded along +z into the x-z plane, extruded along +y.
_XY_TO_XZ = rotation_matrix(np.pi / 2.0, [1.0, 0.0, 0.0])


def _circle(radius_m: float, points: int = 12) -> np.ndarray:
    """(points, 2) counter-clockwise circle [m]."""
    t = np.linspace(0.0, 2.0 * np.pi, points, endpoint=False)
    return radius_m * np.column_stack([np.cos(t), np.sin(t)])


def _rod(start_m, stop_m, radius_m: float) -> Solid:
    """A straight cylinder between two points, as one convex part [m]."""
    start, stop = np.asarray(start_m, float), np.asarray(stop_m, float)
    axis = (stop - start) / np.linalg.norm(stop - start)
    helper = np.array([0.0, 0.0, 1.0]) if abs(axis[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    ring = _circle(radius_m, 12)
    disc = ring[:, :1] * u + ring[:, 1:] * v  # (12, 3)
    return convex_solid(np.vstack([start + disc, stop + disc]))


@dataclass(frozen=True)
class GlassesParams:
    """Unfolded glasses standing on the frame's lower edge and the temple tips. Sizes [m];
    ``spread`` is the relative random variation."""

    lens_width_m: float = 0.050
    lens_height_m: float = 0.038
    bridge_m: float = 0.018
    frame_thickness_m: float = 0.004
    temple_length_m: float = 0.135
    spread: float = 0.05


def glasses(rng: np.random.Generator, p: GlassesParams) -> Solid:
    """A front (two lenses in rims and a bridge, extruded) and two bent temples."""
    lw, lh = vary(rng, p.lens_width_m, p.spread), vary(rng, p.lens_height_m, p.spread)
    bridge = vary(rng, p.bridge_m, p.spread)
    temple = vary(rng, p.temple_length_m, p.spread)
    t = p.frame_thickness_m
    rim = 0.003
    cx = (lw + bridge) / 2.0
    lenses = [
        affinity.scale(Point(side * cx, 0.0).buffer(1.0, quad_segs=8), lw / 2 + rim, lh / 2 + rim)
        for side in (-1.0, 1.0)
    ]
    nose = LineString([(-cx + lw / 2, lh * 0.22), (cx - lw / 2, lh * 0.22)]).buffer(0.003)
    front_outline = unary_union([*lenses, nose])
    front = extrude(front_outline, t).transformed(_XY_TO_XZ)  # spans y in [-t, 0]
    front = front.translated((0.0, 0.0, lh / 2 + rim))
    hinge_x = cx + lw / 2 + rim - 0.002
    hinge_z = lh / 2 + rim + lh * 0.25
    pieces = [front]
    for side in (-1.0, 1.0):
        x = side * hinge_x
        pieces.append(box_solid((0.006, 0.012, 0.006), (x, 0.004, hinge_z)))
        bend_y = 0.8 * temple
        pieces.append(box_solid((0.003, bend_y, 0.004), (x, bend_y / 2 + 0.002, hinge_z)))
        tip = np.array([[x - 0.0015, x + 0.0015], [bend_y - 0.002, temple], [hinge_z, 0.002]])
        ear = np.array(
            [
                [xi, yi, zi + dz]
                for xi in tip[0]
                for (yi, zi) in zip(tip[1], tip[2], strict=True)
                for dz in (-0.002, 0.002)
            ]
        )
        pieces.append(convex_solid(ear))
    return union(pieces)


@dataclass(frozen=True)
class StaplerParams:
    """A desk stapler, closed. Sizes [m]; ``spread`` is the relative random variation."""

    length_m: float = 0.15
    width_m: float = 0.036
    height_m: float = 0.048
    spread: float = 0.05


def stapler(rng: np.random.Generator, p: StaplerParams) -> Solid:
    """A base plate, a top arm over a gap, and the rear hinge block, each convex."""
    length, width = vary(rng, p.length_m, p.spread), vary(rng, p.width_m, p.spread)
    height = vary(rng, p.height_m, p.spread)
    base_h, gap = 0.25 * height, 0.12 * height
    arm_h = height - base_h - gap
    arm_len = 0.93 * length
    nose = np.array([[0.5 * length - 0.01, 0.0], [0.5 * length, 0.0]])
    base = convex_solid(
        np.array(
            [
                [x, y, z]
                for x in (-0.5 * length, *nose[:, 0])
                for y in (-width / 2, width / 2)
                for z in (0.0, base_h)
                if not (x == 0.5 * length and z == base_h)
            ]
        )
    )
    x0 = 0.5 * length - arm_len
    arm = convex_solid(
        np.array(
            [
                [x, y, z]
                for x in (x0, x0 + arm_len)
                for y in (-0.42 * width, 0.42 * width)
                for z in (base_h + gap, height - (0.3 * arm_h if x > x0 else 0.0))
            ]
        )
    )
    hinge = box_solid((0.025, 0.8 * width, height), (-0.5 * length + 0.0125, 0.0, height / 2))
    return union([base, arm, hinge])


@dataclass(frozen=True)
class SpoonParams:
    """A tablespoon lying bowl-up, its handle arching over the table. Sizes [m]; ``spread``
    is the relative random variation."""

    length_m: float = 0.185
    bowl_length_m: float = 0.062
    bowl_width_m: float = 0.042
    bowl_depth_m: float = 0.011
    handle_width_m: float = 0.012
    thickness_m: float = 0.0025
    spread: float = 0.05


def spoon(rng: np.random.Generator, p: SpoonParams) -> Solid:
    """A revolved shallow shell stretched into an oval, and a swept strip handle."""
    bl, bw = vary(rng, p.bowl_length_m, p.spread), vary(rng, p.bowl_width_m, p.spread)
    depth = vary(rng, p.bowl_depth_m, p.spread)
    length = vary(rng, p.length_m, p.spread)
    t = p.thickness_m
    r = bw / 2.0
    phi = np.linspace(0.0, np.pi / 2.0, 10)
    outer = np.column_stack([r * np.sin(phi), depth * (1.0 - np.cos(phi))])
    inner = np.column_stack(
        [(r - t) * np.sin(phi[::-1]), t + (depth - t) * (1.0 - np.cos(phi[::-1]))]
    )
    shell = revolve(
        np.vstack([outer, [(r - t, depth)], inner[1:]]), collision_sectors=8, tolerance_m=0.0015
    )
    shell = shell.transformed(np.diag([bl / bw, 1.0, 1.0, 1.0]))
    s = np.linspace(0.0, 1.0, 14)
    start = np.array([bl / 2.0 - 0.004, 0.0, depth - t / 2])
    peak = np.array([bl / 2.0 + 0.35 * (length - bl), 0.0, depth + 0.01])
    end = np.array([bl / 2.0 + (length - bl), 0.0, t / 2 + 0.0005])
    path = (
        ((1 - s) ** 2)[:, None] * start + (2 * s * (1 - s))[:, None] * peak + (s**2)[:, None] * end
    )
    half_w = vary(rng, p.handle_width_m, p.spread) / 2.0
    section = np.array([(-t / 2, -half_w), (t / 2, -half_w), (t / 2, half_w), (-t / 2, half_w)])
    widen = np.column_stack([np.ones_like(s), 0.9 + 1.0 * s**2])  # wider towards the end
    handle = sweep(section, path, widen, collision_segments=4)
    return union([shell, handle])


@dataclass(frozen=True)
class GripTrainerParams:
    """A hand grip trainer (wrist developer) lying flat: two handles in a V joined by a
    torsion spring. Sizes [m]; ``spread`` is the relative random variation."""

    handle_length_m: float = 0.10
    handle_diameter_m: float = 0.028
    opening_m: float = 0.085
    spread: float = 0.05


def wrist_developer(rng: np.random.Generator, p: GripTrainerParams) -> Solid:
    """Two revolved handles, a revolved coil, two wire legs."""
    hl, hr = vary(rng, p.handle_length_m, p.spread), vary(rng, p.handle_diameter_m, p.spread) / 2
    opening = vary(rng, p.opening_m, p.spread)
    profile = np.array(
        [(0.0, 0.0), (0.7 * hr, 0.0), (hr, 0.1 * hl), (hr, 0.9 * hl), (0.7 * hr, hl), (0.0, hl)]
    )
    coil_r = 0.016
    coil = revolve(
        np.array([(coil_r - 0.006, 0.0), (coil_r, 0.0), (coil_r, 0.016), (coil_r - 0.006, 0.016)]),
        sections=24,
        collision_sectors=8,
    ).translated((0.0, 0.0, hr - 0.008))
    pieces = [coil]
    leg = 0.035  # wire from the coil to the top of a handle [m]
    for side in (-1.0, 1.0):
        top = np.array([-leg, side * 0.35 * opening / 2, hr])
        bottom = np.array([-leg - hl, side * opening / 2, hr])
        axis = (bottom - top) / np.linalg.norm(bottom - top)
        handle = revolve(profile, sections=16)
        yaw = np.arctan2(axis[1], axis[0])
        T = rotation_matrix(yaw, [0, 0, 1]) @ rotation_matrix(np.pi / 2, [0, 1, 0])
        pieces.append(handle.transformed(T).translated(top))
        pieces.append(_rod((0.0, side * (coil_r - 0.003), hr), top + 0.01 * axis, 0.0025))
    return union(pieces)


@dataclass(frozen=True)
class PushUpBarParams:
    """One push-up bar: two arched feet and a round handle between them. Sizes [m];
    ``spread`` is the relative random variation."""

    foot_length_m: float = 0.16
    foot_thickness_m: float = 0.025
    handle_height_m: float = 0.10
    handle_length_m: float = 0.12
    handle_diameter_m: float = 0.032
    spread: float = 0.05


def push_up_bar(rng: np.random.Generator, p: PushUpBarParams) -> Solid:
    """Two extruded feet (convex: trapezoid with a round top) and a cylindrical handle."""
    fl = vary(rng, p.foot_length_m, p.spread)
    ft = p.foot_thickness_m
    hz = vary(rng, p.handle_height_m, p.spread)
    hl = vary(rng, p.handle_length_m, p.spread)
    hr = vary(rng, p.handle_diameter_m, p.spread) / 2
    top = Point(0.0, hz).buffer(hr + 0.012, quad_segs=8)
    sole = LineString([(-fl / 2, 0.004), (fl / 2, 0.004)]).buffer(0.004, cap_style="flat")
    outline = top.union(sole).convex_hull
    pieces = []
    for side in (-1.0, 1.0):
        foot = extrude(outline, ft).transformed(_XY_TO_XZ)  # spans y in [-ft, 0]
        pieces.append(foot.translated((0.0, side * (hl / 2 + ft / 2) + ft / 2, 0.0)))
    pieces.append(_rod((0.0, -hl / 2 - 0.005, hz), (0.0, hl / 2 + 0.005, hz), hr))
    return union(pieces)


@dataclass(frozen=True)
class BatParams:
    """A table tennis bat lying flat, its handle flush with the blade's lower face. Sizes [m];
    ``spread`` is the relative random variation."""

    blade_length_m: float = 0.158
    blade_width_m: float = 0.150
    blade_thickness_m: float = 0.006
    handle_length_m: float = 0.10
    handle_width_m: float = 0.026
    handle_thickness_m: float = 0.022
    spread: float = 0.04


def table_tennis_bat(rng: np.random.Generator, p: BatParams) -> Solid:
    """An extruded elliptical blade and a rounded-box handle."""
    a = vary(rng, p.blade_length_m, p.spread) / 2
    b = vary(rng, p.blade_width_m, p.spread) / 2
    hl = vary(rng, p.handle_length_m, p.spread)
    hw, ht = vary(rng, p.handle_width_m, p.spread), vary(rng, p.handle_thickness_m, p.spread)
    blade = extrude(
        affinity.scale(Point(0, 0).buffer(1.0, quad_segs=16), a, b),
        vary(rng, p.blade_thickness_m, p.spread),
    )
    grip = LineString([(a - 0.02, 0.0), (a + hl - hw / 2, 0.0)]).buffer(hw / 2, quad_segs=6)
    handle = extrude(grip, ht)
    return union([blade, handle])


register(
    ObjectGenerator(
        name="glasses",
        category="others",
        split="familiar",
        make=glasses,
        default_params=GlassesParams(),
        density_kg_m3=1200.0,
        material="plastic",
        rgba=(0.10, 0.10, 0.12, 1.0),
    )
)
register(
    ObjectGenerator(
        name="stapler",
        category="others",
        split="familiar",
        make=stapler,
        default_params=StaplerParams(),
        density_kg_m3=1000.0,
        material="metal",
        rgba=(0.20, 0.20, 0.22, 1.0),
    )
)
register(
    ObjectGenerator(
        name="spoon",
        category="others",
        split="familiar",
        make=spoon,
        default_params=SpoonParams(),
        density_kg_m3=6000.0,
        material="metal",
        rgba=(0.80, 0.80, 0.82, 1.0),
    )
)
register(
    ObjectGenerator(
        name="wrist_developer",
        category="others",
        split="unseen",
        make=wrist_developer,
        default_params=GripTrainerParams(),
        density_kg_m3=700.0,
        material="rubber",
        rgba=(0.15, 0.15, 0.15, 1.0),
    )
)
register(
    ObjectGenerator(
        name="push_up_bar",
        category="others",
        split="unseen",
        make=push_up_bar,
        default_params=PushUpBarParams(),
        density_kg_m3=500.0,
        material="rubber",
        rgba=(0.85, 0.25, 0.10, 1.0),
    )
)
register(
    ObjectGenerator(
        name="table_tennis_bat",
        category="others",
        split="unseen",
        make=table_tennis_bat,
        default_params=BatParams(),
        density_kg_m3=650.0,
        material="rubber",
        rgba=(0.75, 0.10, 0.10, 1.0),
    )
)
