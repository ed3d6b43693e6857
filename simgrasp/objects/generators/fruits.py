"""Fruits: solids of revolution (apple, orange, peach, pear, avocado) and a swept banana."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from trimesh.transformations import rotation_matrix

from simgrasp.objects.generators.registry import ObjectGenerator, register, vary
from simgrasp.objects.shapes import Solid, revolve, sweep

#: Profile samples from pole to pole of a fruit.
_PROFILE_POINTS = 40


def _flat_bottom(profile_rz_m: np.ndarray, cut_m: float) -> np.ndarray:
    """The pole-to-pole profile (P, 2) sliced flat ``cut_m`` above its lowest point, where a
    real fruit sits on a small flat patch; ``cut_m = 0`` leaves it as it is [m]."""
    if cut_m <= 0.0:
        return profile_rz_m
    r, z = profile_rz_m[:, 0], profile_rz_m[:, 1]
    z_cut = z.min() + cut_m
    equator = int(np.argmax(r))
    below = np.flatnonzero(z[:equator] < z_cut)
    k = int(below.max()) + 1  # first point of the lower side that stays above the cut
    w = (z_cut - z[k - 1]) / (z[k] - z[k - 1])
    r_cut = r[k - 1] + w * (r[k] - r[k - 1])
    return np.vstack([[(0.0, z_cut), (r_cut, z_cut)], profile_rz_m[k:]])


def _pole_to_pole(height_m: float) -> np.ndarray:
    """Heights (P,) from 0 to ``height_m``, denser near the poles [m]."""
    return height_m * (1.0 - np.cos(np.linspace(0.0, np.pi, _PROFILE_POINTS))) / 2.0


@dataclass(frozen=True)
class RoundFruitParams:
    """A near-spherical fruit standing on its base.

    Attributes:
        diameter_m: widest diameter [m].
        height_m: pole-to-pole height [m].
        top_width_bias: > 0 makes the fruit wider above its middle (an apple's shoulders).
        dimple_m: depth of the dimples at both poles (stalk and base) [m].
        base_cut_m: height of the flat patch it sits on, above its lowest point [m].
        spread: relative random variation of every size of an instance.
    """

    diameter_m: float
    height_m: float
    top_width_bias: float = 0.0
    dimple_m: float = 0.0
    base_cut_m: float = 0.002
    spread: float = 0.05


def round_fruit(rng: np.random.Generator, p: RoundFruitParams) -> Solid:
    """An apple-, orange- or peach-like solid of revolution, z up, base at the bottom."""
    radius = vary(rng, p.diameter_m, p.spread) / 2.0
    height = vary(rng, p.height_m, p.spread)
    bias = p.top_width_bias * (1.0 + rng.uniform(-0.5, 0.5))
    dimple = p.dimple_m * (1.0 + rng.uniform(-0.3, 0.3))
    t = np.linspace(0.0, np.pi, _PROFILE_POINTS)  # pole angle, 0 at the base
    r = radius * np.sin(t) * (1.0 - bias * np.cos(t)) / (1.0 + abs(bias) * 0.5)
    near_base, near_top = np.exp(-((t / 0.45) ** 2)), np.exp(-(((np.pi - t) / 0.45) ** 2))
    z = height * (1.0 - np.cos(t)) / 2.0 + dimple * (near_base - near_top)
    return revolve(_flat_bottom(np.column_stack([r, z]), p.base_cut_m))


@dataclass(frozen=True)
class GourdFruitParams:
    """A pear-like fruit: a wide bulb below a narrower neck.

    Attributes:
        bulb_diameter_m, neck_diameter_m: diameters of the two lobes [m].
        height_m: pole-to-pole length [m].
        lying: True to lay it on its side (an avocado), else it stands on its bulb (a pear).
        waist: how far the middle is pinched in, as a fraction of its radius.
        flatten: vertical squash of a lying fruit's cross-section so it does not roll.
        base_cut_m: height of the flat patch a standing fruit sits on [m].
        spread: relative random variation of every size of an instance.
    """

    bulb_diameter_m: float
    neck_diameter_m: float
    height_m: float
    lying: bool = False
    waist: float = 0.0
    flatten: float = 0.92
    base_cut_m: float = 0.003
    spread: float = 0.05


def gourd_fruit(rng: np.random.Generator, p: GourdFruitParams) -> Solid:
    """A pear or avocado: two spheres joined by the cone tangent to both, with an optional
    waist pinched into the cone, revolved."""
    rb = vary(rng, p.bulb_diameter_m, p.spread) / 2.0
    rn = vary(rng, p.neck_diameter_m, p.spread) / 2.0
    height = vary(rng, p.height_m, p.spread)
    waist = p.waist * (1.0 + rng.uniform(-0.3, 0.3))
    z = _pole_to_pole(height)
    zb, zn = rb, height - rn  # lobe centres on the axis [m]
    slope = np.arcsin((rb - rn) / (zn - zb))  # the tangent cone's half-angle
    z_lo, z_hi = zb + rb * np.sin(slope), zn + rn * np.sin(slope)  # where it touches the lobes
    bulb = np.sqrt(np.clip(rb**2 - (z - zb) ** 2, 0.0, None))
    neck = np.sqrt(np.clip(rn**2 - (z - zn) ** 2, 0.0, None))
    w = np.clip((z - z_lo) / (z_hi - z_lo), 0.0, 1.0)
    cone = np.where(
        (z > z_lo) & (z < z_hi), (1 - w) * rb * np.cos(slope) + w * rn * np.cos(slope), 0
    )
    r = np.maximum.reduce([bulb, neck, cone * (1.0 - waist * np.sin(np.pi * w) ** 2)])
    profile = np.column_stack([r, z])
    if not p.lying:
        return revolve(_flat_bottom(profile, p.base_cut_m))
    # On its side, squashed a little across so it does not roll; the registry's
    # rest_stably then tips it onto both lobes.
    solid = revolve(profile).transformed(rotation_matrix(np.pi / 2.0, [0.0, 1.0, 0.0]))
    return solid.transformed(np.diag([1.0, 1.0, p.flatten, 1.0]))


@dataclass(frozen=True)
class BananaParams:
    """A banana lying on its side.

    Attributes:
        length_m: length along the curved centreline [m].
        width_m: widest cross-section width (horizontal) [m].
        bend_rad: angle the centreline turns through from end to end [rad].
        spread: relative random variation of every size of an instance.
    """

    length_m: float = 0.19
    width_m: float = 0.036
    bend_rad: float = 1.3
    spread: float = 0.06


def banana(rng: np.random.Generator, p: BananaParams) -> Solid:
    """A tapered, slightly flattened tube along a circular arc in the horizontal plane."""
    length = vary(rng, p.length_m, p.spread)
    half_width = vary(rng, p.width_m, p.spread) / 2.0
    bend = vary(rng, p.bend_rad, p.spread)
    arc_radius = length / bend
    s = np.linspace(0.0, 1.0, 28)  # (N,) position along the centreline
    angle = (s - 0.5) * bend
    path = np.column_stack(
        [arc_radius * np.sin(angle), arc_radius * (1.0 - np.cos(angle)), np.full_like(s, 0.0)]
    )
    taper = 0.22 + 0.78 * np.sin(np.pi * s) ** 0.6  # (N,) thick middle, thin tips
    taper[-3:] = 0.2  # the stalk
    ring = np.linspace(0.0, 2.0 * np.pi, 20, endpoint=False)
    section = np.column_stack([0.88 * np.cos(ring), np.sin(ring)]) * half_width  # (u=z, v)
    return sweep(section, path, taper, collision_segments=7)


register(
    ObjectGenerator(
        name="banana",
        category="fruits",
        split="familiar",
        make=banana,
        default_params=BananaParams(),
        density_kg_m3=950.0,
        material="fruit",
        rgba=(0.95, 0.85, 0.25, 1.0),
    )
)
register(
    ObjectGenerator(
        name="apple",
        category="fruits",
        split="familiar",
        make=round_fruit,
        default_params=RoundFruitParams(0.078, 0.072, top_width_bias=0.12, dimple_m=0.008),
        density_kg_m3=820.0,
        material="fruit",
        rgba=(0.78, 0.10, 0.12, 1.0),
    )
)
register(
    ObjectGenerator(
        name="orange",
        category="fruits",
        split="familiar",
        make=round_fruit,
        default_params=RoundFruitParams(0.076, 0.071, dimple_m=0.003),
        density_kg_m3=900.0,
        material="fruit",
        rgba=(1.0, 0.55, 0.05, 1.0),
    )
)
register(
    ObjectGenerator(
        name="peach",
        category="fruits",
        split="unseen",
        make=round_fruit,
        default_params=RoundFruitParams(0.068, 0.066, top_width_bias=-0.05, dimple_m=0.004),
        density_kg_m3=950.0,
        material="fruit",
        rgba=(0.98, 0.62, 0.45, 1.0),
    )
)
register(
    ObjectGenerator(
        name="pear",
        category="fruits",
        split="unseen",
        make=gourd_fruit,
        default_params=GourdFruitParams(0.068, 0.042, 0.105, waist=0.12),
        density_kg_m3=950.0,
        material="fruit",
        rgba=(0.72, 0.80, 0.25, 1.0),
    )
)
register(
    ObjectGenerator(
        name="avocado",
        category="fruits",
        split="unseen",
        make=gourd_fruit,
        default_params=GourdFruitParams(0.068, 0.048, 0.10, lying=True, waist=0.02),
        density_kg_m3=1000.0,
        material="fruit",
        rgba=(0.20, 0.30, 0.10, 1.0),
    )
)
