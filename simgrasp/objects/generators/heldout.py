"""A held-out evaluation set: four shape kinds that no library generator uses.

The benchmark's objects and the training families were the shapes the grasp labeller and the
oracle were developed on; these kinds were not, so a run on them (``simgrasp run
--objects-dir``) judges both on shapes nobody tuned them on:

- ``superquadric``: a superellipsoid, boxy to pinched;
- ``star_blob``: a smooth star-shaped blob with random lobes, some of them elongated;
- ``thin_plate``: a flat plate with a random (often concave) outline, some with a hole;
- ``random_union``: a union of overlapping boxes, cylinders, capsules and spheres.

Every mesh is watertight and one body, in metres, turned onto the hull face it rests on
stably (:func:`~simgrasp.objects.shapes.rest_stably`) and put in the object frame (z up,
footprint centred on the origin, lowest point at z = 0). A draw that would not fit the
gripper or that is too thin is redrawn from the same rng; see :class:`Acceptance`.

``python -m simgrasp.objects.generators.heldout --out DIR [--seed 0] [--per-kind 8]`` writes
``DIR/<kind>/<kind>_<i>.obj``, one sub-folder (category) per kind.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely.geometry
import trimesh
from trimesh.transformations import random_rotation_matrix, rotation_matrix

from simgrasp.errors import UserError
from simgrasp.objects.meshfile import write_obj
from simgrasp.objects.shapes import Solid, rest_stably, to_object_frame
from simgrasp.output_paths import writable_folder
from simgrasp.registry import Registry

#: Draws of one mesh before a kind is taken to be unable to meet its acceptance.
MAX_DRAWS = 200


@dataclass(frozen=True)
class Acceptance:
    """What a drawn mesh must meet once at rest in the object frame, else it is redrawn.

    Attributes:
        max_width_m: the narrower side of the horizontal bounding box at most this (below
            the gripper's 0.10 m opening) [m].
        min_side_m: every side of the bounding box at least this [m].
        min_height_m: the vertical side at least this (a plate is thinner than
            ``min_side_m``) [m].
        max_size_m: the longest side at most this [m].
    """

    max_width_m: float = 0.09
    min_side_m: float = 0.015
    min_height_m: float = 0.015
    max_size_m: float = 0.18

    def accepts(self, mesh: trimesh.Trimesh) -> bool:
        """Whether ``mesh`` (object frame) is one watertight body of positive volume whose
        bounding box meets these sizes."""
        if not mesh.is_watertight or mesh.body_count != 1 or mesh.volume <= 0.0:
            return False
        x_m, y_m, z_m = (float(v) for v in mesh.extents)
        return (
            min(x_m, y_m) <= self.max_width_m
            and min(x_m, y_m) >= self.min_side_m
            and z_m >= self.min_height_m
            and max(x_m, y_m, z_m) <= self.max_size_m
        )


def _drawn_until_accepted(
    rng: np.random.Generator,
    draw: Callable[[np.random.Generator], trimesh.Trimesh],
    acceptance: Acceptance,
) -> trimesh.Trimesh:
    """The first mesh of ``draw(rng)`` that, at rest in the object frame, ``acceptance``
    accepts; ``RuntimeError`` after :data:`MAX_DRAWS` draws (ranges that cannot be met)."""
    for _ in range(MAX_DRAWS):
        mesh = draw(rng)
        if mesh.volume < 0.0:
            mesh.invert()
        rested = to_object_frame(rest_stably(Solid(visual=mesh, convex_parts=()))).visual
        if acceptance.accepts(rested):
            return rested
    raise RuntimeError(f"no acceptable mesh in {MAX_DRAWS} draws; widen {acceptance}")


def _signed_power(values: np.ndarray, exponent: float) -> np.ndarray:
    """``sign(values) * |values| ** exponent``, elementwise."""
    return np.sign(values) * np.abs(values) ** exponent


@dataclass(frozen=True)
class SuperquadricParams:
    """A superellipsoid ``(|x/a|^(2/e2) + |y/b|^(2/e2))^(e2/e1) + |z/c|^(2/e1) = 1``; with
    both exponents at most 2 it is convex.

    Attributes:
        semi_axis_xy_m: range of the horizontal semi-axes a and b [m].
        semi_axis_z_m: range of the vertical semi-axis c [m].
        exponent: range of e1 (latitude) and e2 (longitude): < 1 boxy, 1 an ellipsoid, 2
            pinched (an octahedron at 2).
        rings, segments: latitude rings between the poles, and points per ring.
        acceptance: what a drawn mesh must meet.
    """

    semi_axis_xy_m: tuple[float, float] = (0.015, 0.05)
    semi_axis_z_m: tuple[float, float] = (0.015, 0.05)
    exponent: tuple[float, float] = (0.3, 2.0)
    rings: int = 48
    segments: int = 64
    acceptance: Acceptance = Acceptance()


def superellipsoid_mesh(
    semi_axes_m: tuple[float, float, float], e1: float, e2: float, rings: int, segments: int
) -> trimesh.Trimesh:
    """A superellipsoid centred on the origin, meshed on a latitude-longitude grid [m].

    The grid has ``rings`` rings of ``segments`` points strictly between the poles and one
    vertex at each pole, joined to its nearest ring by a fan, so the mesh is closed.
    """
    a, b, c = semi_axes_m
    eta = np.linspace(-np.pi / 2, np.pi / 2, rings + 2)[1:-1]  # (R,) latitudes, poles apart
    omega = np.linspace(-np.pi, np.pi, segments, endpoint=False)  # (S,) longitudes
    eta_g, omega_g = np.meshgrid(eta, omega, indexing="ij")  # (R, S)
    ring_r = _signed_power(np.cos(eta_g), e1)
    ring = np.stack(
        [
            a * ring_r * _signed_power(np.cos(omega_g), e2),
            b * ring_r * _signed_power(np.sin(omega_g), e2),
            c * _signed_power(np.sin(eta_g), e1),
        ],
        axis=-1,
    ).reshape(-1, 3)
    south, north = rings * segments, rings * segments + 1
    vertices = np.vstack([ring, [[0.0, 0.0, -c], [0.0, 0.0, c]]])
    index = np.arange(rings * segments).reshape(rings, segments)
    nxt = np.roll(index, -1, axis=1)
    quads_lo, quads_lo_next = index[:-1].ravel(), nxt[:-1].ravel()
    quads_hi, quads_hi_next = index[1:].ravel(), nxt[1:].ravel()
    faces = np.vstack(
        [
            np.column_stack([quads_lo, quads_lo_next, quads_hi_next]),
            np.column_stack([quads_lo, quads_hi_next, quads_hi]),
            np.column_stack([np.full(segments, south), nxt[0], index[0]]),
            np.column_stack([np.full(segments, north), index[-1], nxt[-1]]),
        ]
    )
    return trimesh.Trimesh(vertices, faces, process=False)


def superquadric(
    rng: np.random.Generator, params: SuperquadricParams = SuperquadricParams()
) -> trimesh.Trimesh:
    """A superellipsoid with random semi-axes and exponents, turned about z by a random angle,
    at rest in the object frame [m]."""

    def draw(rng: np.random.Generator) -> trimesh.Trimesh:
        a, b = rng.uniform(*params.semi_axis_xy_m, size=2)
        c = rng.uniform(*params.semi_axis_z_m)
        e1, e2 = rng.uniform(*params.exponent, size=2)
        mesh = superellipsoid_mesh((a, b, c), e1, e2, params.rings, params.segments)
        return mesh.apply_transform(rotation_matrix(rng.uniform(0.0, 2 * np.pi), [0, 0, 1]))

    return _drawn_until_accepted(rng, draw, params.acceptance)


@dataclass(frozen=True)
class StarBlobParams:
    """A star-shaped blob: an icosphere whose vertex at direction d is moved to radius
    ``base * (1 + sum_k amplitude_k * cos(order_k * angle(d, axis_k)))``, then stretched.

    Attributes:
        base_radius_m: range of the base radius [m].
        lobes: range of the number of cosine lobes (inclusive).
        lobe_order: range of each lobe's order (inclusive): 2 makes an oval or a waist, 3
            and 4 rings of bumps and hollows around the lobe's axis (order 1 would only shift
            the blob and keep it nearly convex).
        total_amplitude: range of the lobes' summed absolute amplitude (the radius stays at
            least ``1 - max`` of the base).
        stretch: range of the stretch of the first axis of a random frame; the other two
            axes get a factor in ``squash``.
        squash: range of the factors of the two other axes.
        subdivisions: icosphere subdivisions (3: 642 vertices).
        acceptance: what a drawn mesh must meet (up to 14 cm long).
    """

    base_radius_m: tuple[float, float] = (0.02, 0.045)
    lobes: tuple[int, int] = (2, 5)
    lobe_order: tuple[int, int] = (2, 4)
    total_amplitude: tuple[float, float] = (0.3, 0.65)
    stretch: tuple[float, float] = (1.0, 2.2)
    squash: tuple[float, float] = (0.6, 1.0)
    subdivisions: int = 3
    acceptance: Acceptance = Acceptance(max_size_m=0.14)


def _unit_vectors(rng: np.random.Generator, count: int) -> np.ndarray:
    """``count`` directions (count, 3) uniform on the unit sphere."""
    vectors = rng.normal(size=(count, 3))
    return vectors / np.linalg.norm(vectors, axis=1, keepdims=True)


def star_blob(
    rng: np.random.Generator, params: StarBlobParams = StarBlobParams()
) -> trimesh.Trimesh:
    """A random star-shaped, generally non-convex blob at rest in the object frame [m]."""

    def draw(rng: np.random.Generator) -> trimesh.Trimesh:
        sphere = trimesh.creation.icosphere(subdivisions=params.subdivisions)
        directions = np.asarray(sphere.vertices)  # (V, 3) unit vectors
        count = int(rng.integers(params.lobes[0], params.lobes[1] + 1))
        axes = _unit_vectors(rng, count)  # (K, 3)
        orders = rng.integers(params.lobe_order[0], params.lobe_order[1] + 1, size=count)
        weights = rng.uniform(-1.0, 1.0, size=count)
        amplitudes = weights / np.abs(weights).sum() * rng.uniform(*params.total_amplitude)
        angles = np.arccos(np.clip(directions @ axes.T, -1.0, 1.0))  # (V, K)
        bumps = np.cos(orders * angles) @ amplitudes  # (V,)
        points = directions * (rng.uniform(*params.base_radius_m) * (1.0 + bumps))[:, None]
        frame = random_rotation_matrix(rand=rng.random(3))[:3, :3]
        factors = [rng.uniform(*params.stretch), *rng.uniform(*params.squash, size=2)]
        stretched = points @ frame @ np.diag(factors) @ frame.T
        return trimesh.Trimesh(stretched, sphere.faces, process=False)

    return _drawn_until_accepted(rng, draw, params.acceptance)


@dataclass(frozen=True)
class ThinPlateParams:
    """A flat plate: a random polygon outline extruded, sometimes with a round hole.

    Attributes:
        thickness_m: range of the plate's thickness [m].
        corners: range of the outline's number of corners (inclusive).
        length_m, width_m: ranges of the outline's bounding box sides along x and y [m].
        min_radius: the corners' radii around the centre are drawn in ``[min_radius, 1]``
            (before scaling): low values give deep notches.
        convex_share: share of outlines replaced by their convex hull.
        hole_share: share of plates given a round hole.
        hole_radius_m: range of the hole's radius [m].
        hole_margin_m: material left between the hole and the outline [m].
        acceptance: what a drawn mesh must meet (any thickness above 0.5 mm).
    """

    thickness_m: tuple[float, float] = (0.003, 0.012)
    corners: tuple[int, int] = (5, 9)
    length_m: tuple[float, float] = (0.06, 0.18)
    width_m: tuple[float, float] = (0.04, 0.09)
    min_radius: float = 0.3
    convex_share: float = 0.25
    hole_share: float = 1.0 / 3.0
    hole_radius_m: tuple[float, float] = (0.004, 0.012)
    hole_margin_m: float = 0.006
    acceptance: Acceptance = Acceptance(min_height_m=0.0025)


def _plate_outline(rng: np.random.Generator, params: ThinPlateParams) -> shapely.geometry.Polygon:
    """A simple polygon, star-shaped about its centre (convex for ``convex_share`` of
    draws), scaled so that its bounding box is a random length (x) by width (y) [m]."""
    count = int(rng.integers(params.corners[0], params.corners[1] + 1))
    slots = (np.arange(count) + rng.uniform(0.1, 0.9, size=count)) / count
    angles = 2 * np.pi * slots  # sorted, so the outline does not cross itself
    radii = rng.uniform(params.min_radius, 1.0, size=count)
    polygon = shapely.geometry.Polygon(
        np.column_stack([np.cos(angles), np.sin(angles)]) * radii[:, None]
    )
    if rng.random() < params.convex_share:
        polygon = polygon.convex_hull
    x0, y0, x1, y1 = polygon.bounds
    corners = np.asarray(polygon.exterior.coords)[:-1]
    scale = [rng.uniform(*params.length_m) / (x1 - x0), rng.uniform(*params.width_m) / (y1 - y0)]
    return shapely.geometry.Polygon((corners - [x0, y0]) * scale)


def thin_plate(
    rng: np.random.Generator, params: ThinPlateParams = ThinPlateParams()
) -> trimesh.Trimesh:
    """A flat plate lying on its face, at rest in the object frame [m]."""

    def draw(rng: np.random.Generator) -> trimesh.Trimesh:
        outline = _plate_outline(rng, params)
        thickness = rng.uniform(*params.thickness_m)
        plate = trimesh.creation.extrude_polygon(outline, thickness)
        if rng.random() >= params.hole_share:
            return plate
        radius = rng.uniform(*params.hole_radius_m)
        room = outline.buffer(-(radius + params.hole_margin_m))
        if room.is_empty:
            return plate
        x0, y0, x1, y1 = room.bounds
        for _ in range(50):
            centre = rng.uniform([x0, y0], [x1, y1])
            if room.contains(shapely.geometry.Point(centre)):
                break
        else:
            return plate
        drill = trimesh.creation.cylinder(radius=radius, height=3 * thickness, sections=48)
        drill.apply_translation([centre[0], centre[1], thickness / 2])
        return trimesh.boolean.difference([plate, drill], engine="manifold")

    return _drawn_until_accepted(rng, draw, params.acceptance)


@dataclass(frozen=True)
class RandomUnionParams:
    """A union of overlapping primitives, each centred on the surface of the one before.

    Attributes:
        parts: range of the number of primitives (inclusive).
        size_m: range of a primitive's sizes: a box's sides, a cylinder's or capsule's
            diameter and length, a sphere's diameter [m].
        acceptance: what a drawn mesh must meet.
    """

    parts: tuple[int, int] = (2, 4)
    size_m: tuple[float, float] = (0.015, 0.08)
    acceptance: Acceptance = Acceptance()


def _primitive(rng: np.random.Generator, size_m: tuple[float, float]) -> trimesh.Trimesh:
    """A box, cylinder, capsule or sphere centred on the origin, randomly turned [m]."""
    kind = int(rng.integers(4))
    sizes = rng.uniform(*size_m, size=3)
    if kind == 0:
        mesh = trimesh.creation.box(extents=sizes)
    elif kind == 1:
        mesh = trimesh.creation.cylinder(radius=sizes[0] / 2, height=sizes[1], sections=48)
    elif kind == 2:
        # A capsule's length counts its caps; the straight part is what is left of it.
        radius = sizes[0] / 2
        straight = max(sizes[1] - 2 * radius, 0.2 * radius)
        mesh = trimesh.creation.capsule(height=straight, radius=radius, count=[32, 32])
    else:
        mesh = trimesh.creation.icosphere(subdivisions=3, radius=sizes[0] / 2)
    return mesh.apply_transform(random_rotation_matrix(rand=rng.random(3)))


def random_union(
    rng: np.random.Generator, params: RandomUnionParams = RandomUnionParams()
) -> trimesh.Trimesh:
    """A multi-part body of overlapping primitives, at rest in the object frame [m]."""

    def draw(rng: np.random.Generator) -> trimesh.Trimesh:
        count = int(rng.integers(params.parts[0], params.parts[1] + 1))
        parts = [_primitive(rng, params.size_m)]
        for _ in range(count - 1):
            points, _faces = trimesh.sample.sample_surface(parts[-1], 1, seed=rng)
            parts.append(_primitive(rng, params.size_m).apply_translation(points[0]))
        return trimesh.boolean.union(parts, engine="manifold")

    return _drawn_until_accepted(rng, draw, params.acceptance)


#: The held-out kinds, in the order that fixes each kind's index in its seed sequence.
HELDOUT_KINDS: Registry[Callable[[np.random.Generator], trimesh.Trimesh]] = Registry(
    "held-out kind"
)
HELDOUT_KINDS.register("superquadric", superquadric)
HELDOUT_KINDS.register("star_blob", star_blob)
HELDOUT_KINDS.register("thin_plate", thin_plate)
HELDOUT_KINDS.register("random_union", random_union)


def heldout_rng(seed: int, kind: str, index: int) -> np.random.Generator:
    """The rng of mesh ``index`` of ``kind`` in the set of ``seed``: its own
    ``SeedSequence([seed, kind's position in HELDOUT_KINDS, index])``."""
    HELDOUT_KINDS.lookup(kind)  # a UserError lists the kinds if ``kind`` is not one
    kind_index = list(HELDOUT_KINDS).index(kind)
    return np.random.default_rng(np.random.SeedSequence([seed, kind_index, index]))


def generate_heldout_set(seed: int, per_kind: int) -> dict[str, list[trimesh.Trimesh]]:
    """``per_kind`` meshes of every kind, by kind name; the same arguments give the same
    meshes (see :func:`heldout_rng`)."""
    return {
        kind: [make(heldout_rng(seed, kind, i)) for i in range(per_kind)]
        for kind, make in HELDOUT_KINDS.items()
    }


def describe(name: str, mesh: trimesh.Trimesh) -> str:
    """One line about ``mesh``: its name, bounding box [cm], watertightness and volume
    [cm^3]."""
    x, y, z = (float(v) * 100 for v in mesh.extents)
    return (
        f"{name}: {x:.1f} x {y:.1f} x {z:.1f} cm, "
        f"watertight {'yes' if mesh.is_watertight else 'NO'}, volume {mesh.volume * 1e6:.1f} cm^3"
    )


def _count(text: str, least: int) -> int:
    """``text`` as an int of at least ``least``, for argparse (which reports the error)."""
    value = int(text)
    if value < least:
        raise argparse.ArgumentTypeError(f"must be at least {least}, got {value}")
    return value


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m simgrasp.objects.generators.heldout",
        description="Write the held-out evaluation meshes as DIR/<kind>/<kind>_<i>.obj "
        f"(kinds: {', '.join(HELDOUT_KINDS)}), for 'simgrasp run --objects-dir DIR'.",
    )
    parser.add_argument("--out", type=Path, required=True, help="the folder to write into")
    parser.add_argument(
        "--seed", type=lambda t: _count(t, 0), default=0, help="set seed, >= 0 (default 0)"
    )
    parser.add_argument(
        "--per-kind",
        type=lambda t: _count(t, 1),
        default=8,
        help="meshes of each kind, >= 1 (default 8)",
    )
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Write the set, one line per mesh on stdout. Bad arguments or an unwritable ``--out``
    are an argparse error (exit 2) and create nothing. Older ``<kind>_<i>.obj`` files in a
    kind's sub-folder that are not part of this set are removed, so that the folder holds
    exactly this set's meshes of that kind."""
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        out = writable_folder(args.out, "--out")
    except UserError as error:
        parser.error(str(error))
    for kind, make in HELDOUT_KINDS.items():
        folder = out / kind
        folder.mkdir(parents=True, exist_ok=True)
        names = [f"{kind}_{i}.obj" for i in range(args.per_kind)]
        for stale in folder.glob(f"{kind}_*.obj"):
            if stale.name not in names:
                stale.unlink()
        for i, name in enumerate(names):
            mesh = make(heldout_rng(args.seed, kind, i))
            write_obj(mesh, folder / name)
            print(describe(f"{kind}/{name}", mesh), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
