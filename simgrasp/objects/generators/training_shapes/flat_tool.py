"""Flat elongated tools lying on a table: spatulas, knives, rulers and (large) keys.

Each is a flat plate, the *blade* (:data:`BLADE_THICKNESS_RANGE_M` thick), and a *handle*
of another, larger thickness: a knife's or spatula's grip, a ruler's raised finger ridge, a
key's bow. Design frame: the blade along +x from about x = 0 (a ruler's from x = 0 to its
length), the handle towards -x (a ruler's ridge on top of it), every piece standing on z = 0;
metres. No point of the top surface lies lower than the blade's top.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry import Point, Polygon
from shapely.geometry import box as rectangle
from shapely.ops import unary_union

from simgrasp.objects.generators.training_shapes.pieces import rounded_bar, uniform
from simgrasp.objects.shapes import Solid, extrude, union

#: The styles a flat tool is drawn in.
FLAT_STYLES = ("spatula", "knife", "ruler", "key")
#: Blade (plate) thickness range of every flat tool [m].
BLADE_THICKNESS_RANGE_M = (0.003, 0.012)
#: A handle is at least this thick, and this much thicker than the blade [m].
MIN_HANDLE_THICKNESS_M = 0.009
MIN_HANDLE_STEP_M = 0.002
#: Longest tool [m].
MAX_LENGTH_M = 0.205
#: How far the blade reaches back under the handle, so the two overlap [m].
_OVERLAP_M = 0.004
#: Outline vertices are snapped to this grid before extruding [m].
_GRID_M = 1e-6


@dataclass(frozen=True)
class FlatToolParams:
    """One flat tool. Sizes [m].

    Attributes:
        style: one of :data:`FLAT_STYLES`.
        blade_length_m, blade_width_m: the plate (a spatula's paddle, a key's bit).
        blade_thickness_m: in :data:`BLADE_THICKNESS_RANGE_M`.
        neck_length_m, neck_width_m: a narrow neck between handle and paddle (spatula),
            0 for none.
        tip: the blade's far end: ``"round"``, ``"square"``, ``"angled"`` or ``"point"``.
        corner_m: corner rounding of the blade's outline.
        slots: slots through a spatula's paddle.
        slot_width_m: their width.
        teeth: notches cut into a key's bit.
        tooth_depth_m: their depth.
        hole_m: radius of a hole through the handle's end (hang hole, key ring) or, for a
            ruler, through the plate near its end; 0 for none.
        handle_length_m, handle_width_m, handle_end_width_m: the handle (grip, ridge or
            bow) along x and across at its front and back.
        handle_thickness_m: at least :data:`MIN_HANDLE_THICKNESS_M` and
            :data:`MIN_HANDLE_STEP_M` more than the blade.
        handle_bevel_m: chamfer of the handle's top edge (0: flat-sided).
        handle_shape: a key's bow: ``"round"``, ``"square"`` or ``"hex"``; ``"bar"`` else.
        bolster_m: length of a wider collar at the handle's front, 0 for none.
    """

    style: str
    blade_length_m: float
    blade_width_m: float
    blade_thickness_m: float
    neck_length_m: float
    neck_width_m: float
    tip: str
    corner_m: float
    slots: int
    slot_width_m: float
    teeth: int
    tooth_depth_m: float
    hole_m: float
    handle_length_m: float
    handle_width_m: float
    handle_end_width_m: float
    handle_thickness_m: float
    handle_bevel_m: float
    handle_shape: str
    bolster_m: float


def _handle_thickness(rng: np.random.Generator, blade_m: float, high_m: float) -> float:
    low = max(MIN_HANDLE_THICKNESS_M, blade_m + MIN_HANDLE_STEP_M)
    return uniform(rng, low, max(high_m, low + 0.001))


def _bevel(rng: np.random.Generator, handle_m: float, blade_m: float) -> float:
    """A chamfer of 1-3 mm that keeps the handle's top above the blade's by >= 1 mm."""
    bevel = min(uniform(rng, 0.001, 0.003), handle_m - blade_m - 0.001)
    return bevel if bevel >= 0.0005 else 0.0


def _hang_hole(rng: np.random.Generator, end_width_m: float, chance: float) -> float:
    """With probability ``chance``, a hang hole's radius (2-5 mm) that leaves >= 3 mm of
    handle round it; 0 else."""
    largest = min(0.005, 0.5 * end_width_m - 0.003)
    if rng.random() >= chance or largest < 0.002:
        return 0.0
    return uniform(rng, 0.002, largest)


def _draw_spatula(rng: np.random.Generator) -> FlatToolParams:
    neck, paddle = uniform(rng, 0.01, 0.035), uniform(rng, 0.045, 0.09)
    width, blade_t = uniform(rng, 0.04, 0.08), uniform(rng, 0.003, 0.006)
    slots = int(rng.choice([0, 0, 2, 3, 4])) if width >= 0.05 else 0
    handle_t = _handle_thickness(rng, blade_t, 0.022)
    bevel = _bevel(rng, handle_t, blade_t) if rng.random() < 0.5 else 0.0
    end_width = uniform(rng, 0.012, 0.028)
    return FlatToolParams(
        style="spatula",
        blade_length_m=paddle,
        blade_width_m=width,
        blade_thickness_m=blade_t,
        neck_length_m=neck,
        neck_width_m=uniform(rng, 0.008, 0.016),
        tip=str(rng.choice(["round", "square", "angled"])),
        corner_m=uniform(rng, 0.002, 0.008),
        slots=slots,
        slot_width_m=uniform(rng, 0.003, 0.005),
        teeth=0,
        tooth_depth_m=0.0,
        hole_m=_hang_hole(rng, end_width, 0.5 if bevel == 0.0 else 0.0),
        handle_length_m=uniform(rng, 0.06, min(0.11, MAX_LENGTH_M - neck - paddle)),
        handle_width_m=uniform(rng, 0.014, 0.024),
        handle_end_width_m=end_width,
        handle_thickness_m=handle_t,
        handle_bevel_m=bevel,
        handle_shape="bar",
        bolster_m=0.0,
    )


def _draw_knife(rng: np.random.Generator) -> FlatToolParams:
    blade, blade_t = uniform(rng, 0.06, 0.12), uniform(rng, 0.003, 0.005)
    handle_t = _handle_thickness(rng, blade_t, 0.020)
    bevel = _bevel(rng, handle_t, blade_t) if rng.random() < 0.7 else 0.0
    end_width = uniform(rng, 0.013, 0.025)
    return FlatToolParams(
        style="knife",
        blade_length_m=blade,
        blade_width_m=uniform(rng, 0.014, 0.032),
        blade_thickness_m=blade_t,
        neck_length_m=0.0,
        neck_width_m=0.0,
        tip="point",
        corner_m=0.0,
        slots=0,
        slot_width_m=0.0,
        teeth=0,
        tooth_depth_m=0.0,
        hole_m=_hang_hole(rng, end_width, 0.4 if bevel == 0.0 else 0.0),
        handle_length_m=uniform(rng, 0.06, min(0.10, MAX_LENGTH_M - blade)),
        handle_width_m=uniform(rng, 0.013, 0.022),
        handle_end_width_m=end_width,
        handle_thickness_m=handle_t,
        handle_bevel_m=bevel,
        handle_shape="bar",
        bolster_m=uniform(rng, 0.006, 0.012) if rng.random() < 0.4 else 0.0,
    )


def _draw_ruler(rng: np.random.Generator) -> FlatToolParams:
    length, width = uniform(rng, 0.10, MAX_LENGTH_M), uniform(rng, 0.02, 0.045)
    blade_t = uniform(rng, 0.003, 0.005)
    # The ridge's centre is above the plate's top, so fingers beside it come down clear.
    ridge_t = uniform(rng, max(MIN_HANDLE_THICKNESS_M, 2.0 * blade_t + 0.002), 0.016)
    ridge_w = uniform(rng, 0.010, min(0.016, width - 0.004))
    hole = uniform(rng, 0.003, min(0.005, 0.25 * width)) if rng.random() < 0.4 else 0.0
    # The ridge, centred, ends short of the hole (2.5 radii from the plate's end).
    ridge = min(length * uniform(rng, 0.4, 0.75), length - 10.0 * hole - 0.004)
    return FlatToolParams(
        style="ruler",
        blade_length_m=length,
        blade_width_m=width,
        blade_thickness_m=blade_t,
        neck_length_m=0.0,
        neck_width_m=0.0,
        tip="square",
        corner_m=uniform(rng, 0.001, 0.004),
        slots=0,
        slot_width_m=0.0,
        teeth=0,
        tooth_depth_m=0.0,
        hole_m=hole,
        handle_length_m=ridge,
        handle_width_m=ridge_w,
        handle_end_width_m=ridge_w,
        handle_thickness_m=ridge_t,
        handle_bevel_m=uniform(rng, 0.001, 0.003),
        handle_shape="bar",
        bolster_m=0.0,
    )


def _draw_key(rng: np.random.Generator) -> FlatToolParams:
    bow = uniform(rng, 0.03, 0.055)
    width, blade_t = uniform(rng, 0.008, 0.016), uniform(rng, 0.004, BLADE_THICKNESS_RANGE_M[1])
    return FlatToolParams(
        style="key",
        blade_length_m=uniform(rng, 0.05, min(0.11, MAX_LENGTH_M - bow)),
        blade_width_m=width,
        blade_thickness_m=blade_t,
        neck_length_m=0.0,
        neck_width_m=0.0,
        tip=str(rng.choice(["square", "angled", "point"])),
        corner_m=0.0,
        slots=0,
        slot_width_m=0.0,
        teeth=int(rng.integers(2, 6)),
        tooth_depth_m=width * uniform(rng, 0.25, 0.45),
        hole_m=bow * uniform(rng, 0.15, 0.22),
        handle_length_m=bow,
        handle_width_m=bow * uniform(rng, 0.8, 1.0),
        handle_end_width_m=bow,
        handle_thickness_m=_handle_thickness(rng, blade_t, min(0.020, blade_t + 0.010)),
        handle_bevel_m=0.0,
        handle_shape=str(rng.choice(["round", "square", "hex"])),
        bolster_m=0.0,
    )


_DRAWS = {"spatula": _draw_spatula, "knife": _draw_knife, "ruler": _draw_ruler, "key": _draw_key}


def draw_flat_tool(rng: np.random.Generator) -> FlatToolParams:
    """A random flat tool: a style drawn uniformly, then its sizes."""
    return _DRAWS[str(rng.choice(FLAT_STYLES))](rng)


def _rounded_rectangle(x0: float, x1: float, half_width: float, corner: float) -> Polygon:
    plain = rectangle(x0, -half_width, x1, half_width)
    corner = min(corner, 0.45 * half_width, 0.45 * (x1 - x0))
    return plain if corner <= 0.0 else plain.buffer(-corner).buffer(corner, quad_segs=4)


def _tipped(outline: Polygon, p: FlatToolParams, x_end: float) -> Polygon:
    """``outline`` (ending square at ``x_end``) with its end shaped as ``p.tip``."""
    w = 0.5 * p.blade_width_m
    if p.tip == "round":
        reach = min(w, 0.4 * p.blade_length_m)
        end = affinity.scale(Point(x_end - reach, 0.0).buffer(1.0, quad_segs=8), reach, w)
        return unary_union([outline.intersection(rectangle(-1.0, -1.0, x_end - reach, 1.0)), end])
    if p.tip == "angled":
        cut = min(0.8 * w, 0.4 * p.blade_length_m)
        return outline.difference(
            Polygon(
                [(x_end - cut, w + 1e-3), (x_end + 1e-3, w + 1e-3), (x_end + 1e-3, w - 2.0 * cut)]
            )
        )
    if p.tip == "point":
        reach = min(1.5 * w, 0.5 * p.blade_length_m)
        point = Polygon(
            [(x_end - reach, -w), (x_end, -0.3 * w), (x_end, 0.3 * w), (x_end - reach, w)]
        )
        return unary_union([outline.intersection(rectangle(-1.0, -1.0, x_end - reach, 1.0)), point])
    return outline


def _knife_blade(p: FlatToolParams) -> Polygon:
    """A straight spine (+y), an edge that sweeps up to the point."""
    w, length = 0.5 * p.blade_width_m, p.blade_length_m
    s = np.linspace(0.0, 1.0, 10)
    start, control, tip = (
        np.array([0.45 * length, -w]),
        np.array([length, -w]),
        np.array([length, 0.55 * w]),
    )
    curve = (
        ((1 - s) ** 2)[:, None] * start
        + (2 * s * (1 - s))[:, None] * control
        + (s**2)[:, None] * tip
    )
    spine_end = (length - 0.12 * length, w)
    return Polygon([(-_OVERLAP_M, -w), *map(tuple, curve), spine_end, (-_OVERLAP_M, w)])


def _ruler_plate(p: FlatToolParams) -> Polygon:
    """A rounded rectangle from x = 0 to the ruler's length, a hang hole near its end."""
    plate = _rounded_rectangle(0.0, p.blade_length_m, 0.5 * p.blade_width_m, p.corner_m)
    if p.hole_m <= 0.0:
        return plate
    return plate.difference(
        Point(p.blade_length_m - 2.5 * p.hole_m, 0.0).buffer(p.hole_m, quad_segs=6)
    )


def _key_bit(p: FlatToolParams) -> Polygon:
    """A bar with its tip, ``teeth`` notches cut into its -y edge in the outer half."""
    w, end = 0.5 * p.blade_width_m, p.blade_length_m
    bit = _tipped(rectangle(-_OVERLAP_M, -w, end, w), p, end)
    pitch = 0.5 * end / (p.teeth + 1)
    notches = [
        rectangle(
            0.45 * end + k * pitch, -w - 1e-3, 0.45 * end + (k + 0.5) * pitch, -w + p.tooth_depth_m
        )
        for k in range(p.teeth)
    ]
    return bit.difference(unary_union(notches))


def _spatula_blade(p: FlatToolParams) -> Polygon:
    """A narrow neck from the handle, then the paddle with its tip and slots."""
    start, end = p.neck_length_m, p.neck_length_m + p.blade_length_m
    neck = rectangle(-_OVERLAP_M, -0.5 * p.neck_width_m, start + 0.002, 0.5 * p.neck_width_m)
    paddle = _tipped(_rounded_rectangle(start, end, 0.5 * p.blade_width_m, p.corner_m), p, end)
    outline = unary_union([neck, paddle])
    pitch = p.blade_width_m / (p.slots + 1)
    slot = _rounded_rectangle(
        start + 0.2 * p.blade_length_m,
        start + 0.7 * p.blade_length_m,
        0.5 * p.slot_width_m,
        0.5 * p.slot_width_m,
    )
    for k in range(1, p.slots + 1):
        outline = outline.difference(
            affinity.translate(slot, 0.0, -0.5 * p.blade_width_m + k * pitch)
        )
    return outline


_BLADES = {
    "knife": _knife_blade,
    "ruler": _ruler_plate,
    "key": _key_bit,
    "spatula": _spatula_blade,
}


def _bow_outline(p: FlatToolParams) -> Polygon:
    """A key's bow centred at x = -bow / 2 + overlap, its ring hole a quarter of the way
    back from its centre (clear of the bit)."""
    a, b = 0.5 * p.handle_length_m, 0.5 * p.handle_width_m
    centre = (-a + _OVERLAP_M, 0.0)
    if p.handle_shape == "round":
        bow = affinity.scale(Point(centre).buffer(1.0, quad_segs=10), a, b)
    elif p.handle_shape == "hex":
        t = np.linspace(0.0, 2.0 * np.pi, 6, endpoint=False)
        bow = Polygon(
            np.column_stack([centre[0] + a * np.cos(t), b * np.sin(t) / np.cos(np.pi / 6)])
        )
    else:
        bow = _rounded_rectangle(centre[0] - a, centre[0] + a, b, 0.25 * b)
    hole = Point(centre[0] - 0.25 * a, 0.0).buffer(p.hole_m, quad_segs=8)
    return bow.difference(hole)


def _grip(p: FlatToolParams) -> list[Solid]:
    """A spatula's or knife's grip along -x from x = 0, and its bolster."""
    back = -p.handle_length_m
    front_r, back_r = 0.5 * p.handle_width_m, 0.5 * p.handle_end_width_m
    t = p.handle_thickness_m
    pieces = []
    if p.handle_bevel_m > 0.0:
        pieces.append(
            rounded_bar(
                (-front_r, 0.0), (back + back_r, 0.0), 2 * front_r, 2 * back_r, t, p.handle_bevel_m
            )
        )
    else:
        outline = unary_union(
            [
                Point(-front_r, 0.0).buffer(front_r, quad_segs=8),
                Point(back + back_r, 0.0).buffer(back_r, quad_segs=8),
            ]
        ).convex_hull
        if p.hole_m > 0.0:
            hole = Point(back + back_r, 0.0).buffer(p.hole_m, quad_segs=6)
            outline = outline.difference(hole)
        pieces.append(_plate(outline, t))
    if p.bolster_m > 0.0:
        width = max(p.handle_width_m, p.blade_width_m) + 0.003
        pieces.append(_plate(_rounded_rectangle(-p.bolster_m, 0.0, 0.5 * width, 0.002), t))
    return pieces


def _plate(outline: Polygon, thickness_m: float) -> Solid:
    """``outline`` extruded, its (near-)duplicate vertices merged first; a ValueError if the
    outline fell apart or the extrusion is not a closed volume (a redraw follows)."""
    outline = shapely.set_precision(outline, _GRID_M).simplify(_GRID_M)
    if not isinstance(outline, Polygon) or outline.is_empty:
        raise ValueError(f"a flat tool outline is a {outline.geom_type}, not one polygon")
    plate = extrude(outline, thickness_m)
    if not plate.visual.is_volume:
        raise ValueError("a flat tool outline extruded to an open mesh")
    return plate


def make_flat_tool(rng: np.random.Generator, p: FlatToolParams) -> Solid:
    """The tool in its design frame (see the module docstring); ``rng`` is unused (the
    params hold every random choice)."""
    del rng
    pieces = [_plate(_BLADES[p.style](p), p.blade_thickness_m)]
    if p.style == "ruler":
        half = 0.5 * p.handle_length_m
        middle = 0.5 * p.blade_length_m
        r = 0.5 * p.handle_width_m
        pieces.append(
            rounded_bar(
                (middle - half + r, 0.0),
                (middle + half - r, 0.0),
                2 * r,
                2 * r,
                p.handle_thickness_m,
                p.handle_bevel_m,
            )
        )
    elif p.style == "key":
        pieces.append(_plate(_bow_outline(p), p.handle_thickness_m))
    else:
        pieces += _grip(p)
    return union(pieces)
