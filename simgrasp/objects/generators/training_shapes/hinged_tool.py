"""Hinged two-handled tools (plier-, scissor- and clamp-like) lying flat on a table.

Two arms cross at a pivot disc. Design frame: the pivot at the origin, the jaws towards +x,
the handles towards -x, every piece standing on z = 0 (the tool lies flat); metres and
radians. Arm ``s`` (s = -1 or +1) has its handle on the side y * s > 0 and its jaw on the
other side: the arms cross like an X, or like closed pliers when the jaws' angle is small.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simgrasp.objects.generators.training_shapes.pieces import (
    along,
    disc,
    polygon_ring,
    rounded_bar,
    uniform,
)
from simgrasp.objects.shapes import Solid, union

#: The styles a hinged tool is drawn in.
HINGED_STYLES = ("plier", "scissor", "clamp")
#: Longest tool, jaw tip to handle end (or ring end) [m].
MAX_LENGTH_M = 0.20


@dataclass(frozen=True)
class HingedToolParams:
    """One hinged tool. Lengths [m], angles [rad].

    Attributes:
        style: one of :data:`HINGED_STYLES` (a name for the record; the sizes say it all).
        jaw_length_m: pivot centre to jaw tip.
        jaw_width_m, jaw_tip_width_m: a jaw's width at the pivot and at its tip.
        jaw_thickness_m: the jaws' height above the table.
        jaw_half_angle_rad: each jaw's angle off the x axis; the jaws open by twice this.
        jaw_pad_m: diameter of a round pad at each jaw tip (a clamp), 0 for none.
        handle_length_m: pivot centre to handle end, along the handle.
        handle_width_m, handle_end_width_m: a handle's width at the pivot and at its end.
        handle_thickness_m: the handles' height above the table.
        handle_gap_m: the clear gap between the two handle ends (or finger rings).
        handle_bow_m: outward bow of each handle's middle off its straight line (>= 0).
        ring_m: (length along the handle, width across it) of a finger ring beyond each
            handle end, outer size; (0, 0) for none.
        ring_wall_m: the ring's bar width.
        ring_sides: straight bars the ring is made of.
        pivot_radius_m, pivot_thickness_m: the hinge disc (thicker than the arms).
    """

    style: str
    jaw_length_m: float
    jaw_width_m: float
    jaw_tip_width_m: float
    jaw_thickness_m: float
    jaw_half_angle_rad: float
    jaw_pad_m: float
    handle_length_m: float
    handle_width_m: float
    handle_end_width_m: float
    handle_thickness_m: float
    handle_gap_m: float
    handle_bow_m: float
    ring_m: tuple[float, float]
    ring_wall_m: float
    ring_sides: int
    pivot_radius_m: float
    pivot_thickness_m: float

    def handle_half_angle_rad(self) -> float:
        """Each handle's angle off the -x axis, so the ends (or rings) are ``handle_gap_m``
        apart: ``2 reach sin(angle) = gap + lateral size`` of the end."""
        if self.ring_m[0] > 0.0:
            reach = self.handle_length_m + 0.5 * self.ring_m[0]
            size = self.ring_m[1]
        else:
            reach, size = self.handle_length_m, self.handle_end_width_m
        return float(np.arcsin(min((self.handle_gap_m + size) / (2.0 * reach), 0.6)))


def _deg(rng: np.random.Generator, low_deg: float, high_deg: float) -> float:
    """An angle drawn uniformly between two in degrees, in radians."""
    return float(np.deg2rad(rng.uniform(low_deg, high_deg)))


def _draw_plier(rng: np.random.Generator) -> HingedToolParams:
    length = uniform(rng, 0.12, MAX_LENGTH_M)
    jaw = length * uniform(rng, 0.25, 0.38)
    jaw_t, handle_w = uniform(rng, 0.008, 0.013), uniform(rng, 0.009, 0.015)
    jaw_w = uniform(rng, 0.014, 0.024)
    handle_t = uniform(rng, max(jaw_t, 0.009), 0.016)
    return HingedToolParams(
        style="plier",
        jaw_length_m=jaw,
        jaw_width_m=jaw_w,
        jaw_tip_width_m=uniform(rng, 0.004, 0.009),
        jaw_thickness_m=jaw_t,
        jaw_half_angle_rad=_deg(rng, 1.5, 7.0),
        jaw_pad_m=0.0,
        handle_length_m=length - jaw,
        handle_width_m=handle_w,
        handle_end_width_m=uniform(rng, 0.011, 0.020),
        handle_thickness_m=handle_t,
        handle_gap_m=uniform(rng, 0.012, 0.05),
        handle_bow_m=uniform(rng, 0.0, 0.008),
        ring_m=(0.0, 0.0),
        ring_wall_m=0.0,
        ring_sides=0,
        pivot_radius_m=max(jaw_w, handle_w) / 2.0 + uniform(rng, 0.002, 0.006),
        pivot_thickness_m=max(jaw_t, handle_t) + uniform(rng, 0.0, 0.003),
    )


def _draw_scissor(rng: np.random.Generator) -> HingedToolParams:
    length = uniform(rng, 0.13, MAX_LENGTH_M)
    ring_length = uniform(rng, 0.026, 0.042)
    jaw = (length - ring_length) * uniform(rng, 0.5, 0.65)
    jaw_t, handle_w = uniform(rng, 0.004, 0.007), uniform(rng, 0.007, 0.011)
    jaw_w = uniform(rng, 0.010, 0.018)
    handle_t = uniform(rng, 0.008, 0.012)
    return HingedToolParams(
        style="scissor",
        jaw_length_m=jaw,
        jaw_width_m=jaw_w,
        jaw_tip_width_m=uniform(rng, 0.0015, 0.004),
        jaw_thickness_m=jaw_t,
        jaw_half_angle_rad=_deg(rng, 3.0, 18.0),
        jaw_pad_m=0.0,
        handle_length_m=length - ring_length - jaw,
        handle_width_m=handle_w,
        handle_end_width_m=handle_w,
        handle_thickness_m=handle_t,
        handle_gap_m=uniform(rng, 0.004, 0.02),
        handle_bow_m=uniform(rng, 0.0, 0.004),
        ring_m=(ring_length, ring_length * uniform(rng, 0.65, 1.0)),
        ring_wall_m=uniform(rng, 0.004, 0.007),
        ring_sides=int(rng.integers(5, 9)),
        pivot_radius_m=max(jaw_w, handle_w) / 2.0 + uniform(rng, 0.002, 0.005),
        pivot_thickness_m=max(jaw_t, handle_t) + uniform(rng, 0.0, 0.002),
    )


def _draw_clamp(rng: np.random.Generator) -> HingedToolParams:
    length = uniform(rng, 0.10, 0.18)
    jaw = length * uniform(rng, 0.35, 0.5)
    jaw_t, handle_w = uniform(rng, 0.009, 0.015), uniform(rng, 0.012, 0.020)
    jaw_w = uniform(rng, 0.016, 0.026)
    handle_t = uniform(rng, 0.010, 0.018)
    return HingedToolParams(
        style="clamp",
        jaw_length_m=jaw,
        jaw_width_m=jaw_w,
        jaw_tip_width_m=uniform(rng, 0.008, 0.014),
        jaw_thickness_m=jaw_t,
        jaw_half_angle_rad=_deg(rng, 3.0, 14.0),
        jaw_pad_m=uniform(rng, 0.012, 0.022) if rng.random() < 0.5 else 0.0,
        handle_length_m=length - jaw,
        handle_width_m=handle_w,
        handle_end_width_m=uniform(rng, 0.014, 0.024),
        handle_thickness_m=handle_t,
        handle_gap_m=uniform(rng, 0.02, 0.06),
        handle_bow_m=uniform(rng, 0.0, 0.010),
        ring_m=(0.0, 0.0),
        ring_wall_m=0.0,
        ring_sides=0,
        pivot_radius_m=max(jaw_w, handle_w) / 2.0 + uniform(rng, 0.004, 0.009),
        pivot_thickness_m=max(jaw_t, handle_t) + uniform(rng, 0.002, 0.006),
    )


_DRAWS = {"plier": _draw_plier, "scissor": _draw_scissor, "clamp": _draw_clamp}


def draw_hinged_tool(rng: np.random.Generator) -> HingedToolParams:
    """A random hinged tool: a style drawn uniformly, then its sizes."""
    return _DRAWS[str(rng.choice(HINGED_STYLES))](rng)


def _jaw(p: HingedToolParams, side: float) -> list[Solid]:
    """Arm ``side``'s jaw (on the side y * side < 0), and its pad."""
    tip = along(-side * p.jaw_half_angle_rad, p.jaw_length_m)
    pieces = [rounded_bar((0.0, 0.0), tip, p.jaw_width_m, p.jaw_tip_width_m, p.jaw_thickness_m)]
    if p.jaw_pad_m > 0.0:
        pieces.append(disc(tip, p.jaw_pad_m / 2.0, p.jaw_thickness_m))
    return pieces


def _handle(p: HingedToolParams, side: float) -> list[Solid]:
    """Arm ``side``'s handle (on the side y * side > 0): two bars through a bowed middle,
    and the finger ring beyond its end."""
    angle = p.handle_half_angle_rad()
    heading = np.pi - side * angle
    end = along(heading, p.handle_length_m)
    outward = np.array([np.sin(angle), side * np.cos(angle)])
    middle = 0.5 * end + p.handle_bow_m * outward
    middle_width = 0.5 * (p.handle_width_m + p.handle_end_width_m)
    t = p.handle_thickness_m
    pieces = [
        rounded_bar((0.0, 0.0), middle, p.handle_width_m, middle_width, t),
        rounded_bar(middle, end, middle_width, p.handle_end_width_m, t),
    ]
    if p.ring_m[0] > 0.0:
        length, width = p.ring_m
        centre = along(heading, p.handle_length_m + 0.5 * (length - p.ring_wall_m))
        semi_axes = (0.5 * (length - p.ring_wall_m), 0.5 * (width - p.ring_wall_m))
        pieces += polygon_ring(centre, semi_axes, heading, p.ring_sides, p.ring_wall_m, t)
    return pieces


def make_hinged_tool(rng: np.random.Generator, p: HingedToolParams) -> Solid:
    """The tool in its design frame (see the module docstring); ``rng`` is unused (the
    params hold every random choice)."""
    del rng
    pieces = [disc((0.0, 0.0), p.pivot_radius_m, p.pivot_thickness_m)]
    for side in (-1.0, 1.0):
        pieces += _jaw(p, side) + _handle(p, side)
    return union(pieces)
