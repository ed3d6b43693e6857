"""The training shape families: procedural objects that are never benchmark objects.

Like Cornell's 240 household objects, the simulated dataset shows many *instances* of object
families, not the benchmark's 24 objects themselves. The families are:

- every **familiar** generator of :data:`~simgrasp.objects.generators.GENERATORS`
  (banana, apple, ..., spoon), drawn with a seed other than the benchmark's and with params
  that differ from its defaults: every length scaled by one factor drawn from
  ``LENGTH_SCALE_RANGE`` (the object's size, kept within the gripper) and the generator's
  own per-size ``spread`` widened by ``SPREAD_FACTOR``;
- **generic** shapes (:data:`GENERIC_FAMILIES`): boxes, prisms and cylinders, random convex
  blobs, non-convex blobs made of two to four boxes and capsules, and (from
  :mod:`simgrasp.objects.generators.training_shapes`) hinged two-handled tools (plier-,
  scissor- and clamp-like), thin-walled open containers (bowls, pans, trays, lidless boxes)
  and flat tools (spatulas, knives, rulers, keys).

No generator of an *unseen* object is ever used. :mod:`simgrasp.datagen.training_library`
draws instances of these families, labels them and writes them to disk.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import trimesh

from simgrasp.objects.generators.registry import GENERATORS
from simgrasp.objects.generators.training_shapes import (
    draw_flat_tool,
    draw_hinged_tool,
    draw_rim_container,
    make_flat_tool,
    make_hinged_tool,
    make_rim_container,
)
from simgrasp.objects.shapes import (
    Solid,
    box_solid,
    convex_solid,
    rest_stably,
    revolve,
    to_object_frame,
    union,
)
from simgrasp.registry import Registry

#: Category of the generic shapes (the benchmark's categories name the familiar families).
GENERIC_CATEGORY = "generic"

#: Familiar instances: every length of the default params times a factor from this range.
LENGTH_SCALE_RANGE = (0.85, 1.15)
#: Familiar instances: the generator's per-size random spread times this.
SPREAD_FACTOR = 1.5


@dataclass(frozen=True)
class TrainingFamily:
    """A family of training shapes.

    Attributes:
        name: the family, e.g. ``"banana"`` (a familiar generator) or ``"generic_box"``.
        category: a benchmark category for familiar families, :data:`GENERIC_CATEGORY` else.
        draw_params: ``draw_params(rng) -> params`` (a frozen dataclass) of one instance.
        make: ``make(rng, params) -> Solid`` in the ObjectAsset object frame (z up, resting).
        density_kg_m3: mass = density x visual volume [kg/m^3].
        material: the surface material (sets the friction range).
        rgba: base colour (the dataset recolours every image).
    """

    name: str
    category: str
    draw_params: Callable[[np.random.Generator], Any]
    make: Callable[[np.random.Generator, Any], Solid]
    density_kg_m3: float
    material: str
    rgba: tuple[float, float, float, float]


def scaled_params(params: Any, length_scale: float, spread_factor: float) -> Any:
    """``params`` with every length field (``*_m``: a float or a tuple of floats) times
    ``length_scale`` and ``spread`` times ``spread_factor``; other fields unchanged."""
    changes: dict[str, Any] = {}
    for field in dataclasses.fields(params):
        value = getattr(params, field.name)
        if field.name.endswith("_m") and isinstance(value, float):
            changes[field.name] = value * length_scale
        elif field.name.endswith("_m") and isinstance(value, tuple):
            changes[field.name] = tuple(v * length_scale for v in value)
        elif field.name == "spread":
            changes[field.name] = value * spread_factor
    return dataclasses.replace(params, **changes)


def _familiar_family(name: str) -> TrainingFamily:
    generator = GENERATORS[name]

    def draw_params(rng: np.random.Generator) -> Any:
        scale = float(rng.uniform(*LENGTH_SCALE_RANGE))
        return scaled_params(generator.default_params, scale, SPREAD_FACTOR)

    return TrainingFamily(
        name=name,
        category=generator.category,
        draw_params=draw_params,
        make=lambda rng, params: generator.generate(rng, params),
        density_kg_m3=generator.density_kg_m3,
        material=generator.material,
        rgba=generator.rgba,
    )


# --- generic shapes ---------------------------------------------------------------------------


@dataclass(frozen=True)
class GenericBoxParams:
    """A box; it is turned onto its largest stable face. Side lengths [m]."""

    extents_m: tuple[float, float, float]


@dataclass(frozen=True)
class GenericCylinderParams:
    """A cylinder (``sides`` >= 24) or prism, standing or lying on a flat. Sizes [m]."""

    diameter_m: float
    length_m: float
    sides: int
    lying: bool


@dataclass(frozen=True)
class ConvexBlobParams:
    """The hull of ``n_points`` random points in an ellipsoid of semi-axes ``semi_axes_m``."""

    semi_axes_m: tuple[float, float, float]
    n_points: int


@dataclass(frozen=True)
class PieceSpec:
    """One piece of a non-convex blob: a box or capsule, centre [m], yaw [rad], sizes [m]."""

    kind: str
    centre_m: tuple[float, float, float]
    yaw_rad: float
    size_m: tuple[float, float, float]


@dataclass(frozen=True)
class NonConvexBlobParams:
    """Two to four overlapping boxes and capsules, chained (an L, a T, a bent bar...)."""

    pieces: tuple[PieceSpec, ...]


def _draw_box(rng: np.random.Generator) -> GenericBoxParams:
    across = rng.uniform(0.02, 0.075)  # one side fits between the fingers
    return GenericBoxParams(
        (float(rng.uniform(across, 0.18)), float(across), float(rng.uniform(0.015, 0.08)))
    )


def _make_box(rng: np.random.Generator, p: GenericBoxParams) -> Solid:
    del rng
    return box_solid(p.extents_m)


def _draw_cylinder(rng: np.random.Generator) -> GenericCylinderParams:
    lying = bool(rng.random() < 0.5)
    return GenericCylinderParams(
        diameter_m=float(rng.uniform(0.02, 0.075)),
        length_m=float(rng.uniform(0.06, 0.18) if lying else rng.uniform(0.03, 0.13)),
        sides=int(rng.choice([5, 6, 8, 10, 32])),
        lying=lying,
    )


def _make_cylinder(rng: np.random.Generator, p: GenericCylinderParams) -> Solid:
    del rng
    r = p.diameter_m / 2.0
    solid = revolve(
        np.array([(0.0, 0.0), (r, 0.0), (r, p.length_m), (0.0, p.length_m)]), sections=p.sides
    )
    if not p.lying:
        return solid
    # Roll half a side so a flat faces down (a round one is held by rest_stably's facet).
    solid = solid.transformed(trimesh.transformations.rotation_matrix(np.pi / p.sides, [0, 0, 1]))
    return solid.transformed(trimesh.transformations.rotation_matrix(np.pi / 2.0, [0, 1, 0]))


def _draw_convex_blob(rng: np.random.Generator) -> ConvexBlobParams:
    axes = np.sort(rng.uniform([0.012, 0.012, 0.01], [0.07, 0.04, 0.04]))[::-1]
    semi_axes_m = (float(axes[0]), float(axes[1]), float(axes[2]))
    return ConvexBlobParams(semi_axes_m, int(rng.integers(10, 40)))


def _make_convex_blob(rng: np.random.Generator, p: ConvexBlobParams) -> Solid:
    directions = rng.standard_normal((p.n_points, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    radii = rng.uniform(0.7, 1.0, (p.n_points, 1))
    return convex_solid(directions * radii * np.asarray(p.semi_axes_m))


def _draw_nonconvex_blob(rng: np.random.Generator) -> NonConvexBlobParams:
    pieces = []
    anchor, heading = np.zeros(3), float(rng.uniform(-np.pi, np.pi))
    for _ in range(int(rng.integers(2, 5))):
        length = float(rng.uniform(0.03, 0.08))
        width = float(rng.uniform(0.015, 0.04))
        height = float(rng.uniform(0.012, 0.04))
        heading += float(rng.uniform(-0.6 * np.pi, 0.6 * np.pi))
        along = np.array([np.cos(heading), np.sin(heading), 0.0])
        centre = anchor + along * length * 0.4
        kind = "box" if rng.random() < 0.5 else "capsule"
        size = (length, width, height if kind == "box" else width)
        centre_m = (float(centre[0]), float(centre[1]), float(centre[2]))
        pieces.append(PieceSpec(kind, centre_m, heading, size))
        anchor = centre + along * length * 0.4
    return NonConvexBlobParams(tuple(pieces))


def _make_nonconvex_blob(rng: np.random.Generator, p: NonConvexBlobParams) -> Solid:
    del rng
    solids = []
    for piece in p.pieces:
        length, width, height = piece.size_m
        if piece.kind == "box":
            solid = box_solid(piece.size_m)
        else:  # a capsule along x, ``width`` thick
            capsule = trimesh.creation.capsule(
                height=length - width, radius=width / 2, count=[8, 8]
            )
            capsule.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
            solid = convex_solid(capsule.vertices)
        pose = trimesh.transformations.rotation_matrix(piece.yaw_rad, [0, 0, 1])
        pose[:3, 3] = [piece.centre_m[0], piece.centre_m[1], height / 2]
        solids.append(solid.transformed(pose))
    return union(solids)


def _generic(
    name: str, draw, make, density_kg_m3: float, material: str = "plastic"
) -> TrainingFamily:
    return TrainingFamily(
        name=name,
        category=GENERIC_CATEGORY,
        draw_params=draw,
        make=lambda rng, params: to_object_frame(rest_stably(make(rng, params))),
        density_kg_m3=density_kg_m3,
        material=material,
        rgba=(0.6, 0.6, 0.6, 1.0),
    )


#: The generic shape families, by name.
GENERIC_FAMILIES: dict[str, TrainingFamily] = {
    f.name: f
    for f in (
        _generic("generic_box", _draw_box, _make_box, 400.0),
        _generic("generic_cylinder", _draw_cylinder, _make_cylinder, 600.0),
        _generic("generic_convex_blob", _draw_convex_blob, _make_convex_blob, 700.0),
        _generic("generic_nonconvex_blob", _draw_nonconvex_blob, _make_nonconvex_blob, 600.0),
        # Steel jaws and pivot with lighter grips, like the benchmark's pliers.
        _generic("generic_hinged_tool", draw_hinged_tool, make_hinged_tool, 4000.0, "metal"),
        # Thin-walled plastic: about a polypropylene or ABS container's density.
        _generic("generic_rim_container", draw_rim_container, make_rim_container, 1000.0),
        # A metal blade on a plastic or wooden grip, averaged.
        _generic("generic_flat_tool", draw_flat_tool, make_flat_tool, 3000.0, "metal"),
    )
}

#: Every training family: the familiar generators (registry order), then the generic shapes.
TRAINING_FAMILIES: Registry[TrainingFamily] = Registry("training family", "training families")
for _family in [
    *(_familiar_family(name) for name, g in GENERATORS.items() if g.split == "familiar"),
    *GENERIC_FAMILIES.values(),
]:
    TRAINING_FAMILIES.register(_family.name, _family)


def get_family(name: str) -> TrainingFamily:
    """The training family ``name``; a UserError lists the valid names otherwise."""
    return TRAINING_FAMILIES.lookup(name)
