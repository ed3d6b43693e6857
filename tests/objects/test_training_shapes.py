"""The hinged tool, rim container and flat tool families of the training library: real
meshes, checked for the shape each family promises (two handles, a thin open wall, a flat
plate), for the workspace and the table, and for top-down grasps."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest
import shapely
import trimesh
from shapely.geometry import LineString, MultiPolygon, Polygon

from simgrasp.datagen.training_library import (
    MAX_FOOTPRINT_M,
    MAX_HEIGHT_M,
    MIN_CLEAR_CANDIDATES,
    TrainingInstance,
    benchmark_sha256s,
    build_instance,
    instance_seed,
)
from simgrasp.groundtruth.candidate_cache import load_candidates
from simgrasp.groundtruth.grasp_labels import LabelConfig
from simgrasp.objects.generators.training_families import (
    GENERIC_CATEGORY,
    GENERIC_FAMILIES,
    TRAINING_FAMILIES,
)
from simgrasp.objects.generators.training_shapes import (
    FLAT_STYLES,
    HINGED_STYLES,
    RoundContainerParams,
    TrayContainerParams,
)
from simgrasp.objects.generators.training_shapes.flat_tool import (
    BLADE_THICKNESS_RANGE_M,
    MIN_HANDLE_STEP_M,
)
from simgrasp.objects.generators.training_shapes.rim_container import WALL_RANGE_M
from simgrasp.objects.meshfile import mesh_sha256
from simgrasp.objects.resting_poses import mesh_resting_poses
from simgrasp.objects.shapes import Solid, rest_stably

HINGED, RIM, FLAT = "generic_hinged_tool", "generic_rim_container", "generic_flat_tool"
NEW_FAMILIES = (HINGED, RIM, FLAT)
#: Seeds per style (or container shape) that the per-instance tests check.
SEEDS_PER_STYLE = 2


def _style(params) -> str:
    return params.style if hasattr(params, "style") else params.shape


def _draw(family: str, seed: int) -> tuple[object, Solid]:
    """Params and solid (object frame) of ``family`` drawn as build_instance's first attempt."""
    rng = np.random.default_rng([seed, 0])
    params = GENERIC_FAMILIES[family].draw_params(rng)
    return params, GENERIC_FAMILIES[family].make(rng, params)


def _seeds(family: str, styles: tuple[str, ...]) -> list[int]:
    """The first :data:`SEEDS_PER_STYLE` seeds of every style of ``family``."""
    found: dict[str, list[int]] = {s: [] for s in styles}
    seed = 0
    while any(len(v) < SEEDS_PER_STYLE for v in found.values()):
        rng = np.random.default_rng([seed, 0])
        style = _style(GENERIC_FAMILIES[family].draw_params(rng))
        if len(found[style]) < SEEDS_PER_STYLE:
            found[style].append(seed)
        seed += 1
    return sorted(s for v in found.values() for s in v)


HINGED_SEEDS = _seeds(HINGED, HINGED_STYLES)
RIM_SEEDS = _seeds(RIM, ("round", "tray"))
FLAT_SEEDS = _seeds(FLAT, FLAT_STYLES)
CASES = (
    [(HINGED, s) for s in HINGED_SEEDS]
    + [(RIM, s) for s in RIM_SEEDS]
    + [(FLAT, s) for s in FLAT_SEEDS]
)


def _footprint(mesh: trimesh.Trimesh) -> Polygon | MultiPolygon:
    """The mesh seen from above: the union of its triangles projected on the table."""
    triangles = np.asarray(mesh.triangles)[:, :, :2]
    keep = np.asarray(mesh.area_faces) > 0.0
    keep &= np.abs(np.asarray(mesh.face_normals)[:, 2]) > 1e-6  # not edge-on from above
    return shapely.union_all(shapely.polygons(triangles[keep])).buffer(1e-7).buffer(-1e-7)


def _top_heights(mesh: trimesh.Trimesh, xy: np.ndarray) -> np.ndarray:
    """The height of the first surface a ray straight down meets at each ``xy`` (N, 2);
    NaN where it meets none."""
    origins = np.column_stack([xy, np.full(len(xy), mesh.bounds[1, 2] + 0.05)])
    directions = np.tile([0.0, 0.0, -1.0], (len(xy), 1))
    hits, rays, _ = mesh.ray.intersects_location(origins, directions, multiple_hits=False)
    top = np.full(len(xy), np.nan)
    top[rays] = np.reshape(hits, (-1, 3))[:, 2]
    return top


def _inside_convex(part: trimesh.Trimesh, points: np.ndarray) -> np.ndarray:
    offsets = points[:, None, :] - part.triangles[None, :, 0, :]  # (N, F, 3)
    return np.all(np.einsum("nfk,fk->nf", offsets, part.face_normals) <= 1e-9, axis=1)


# --- the families -----------------------------------------------------------------------------


def test_the_new_families_are_generic_training_families_with_their_materials():
    materials = {HINGED: "metal", RIM: "plastic", FLAT: "metal"}
    for name in NEW_FAMILIES:
        family = GENERIC_FAMILIES[name]
        assert name in TRAINING_FAMILIES and family.category == GENERIC_CATEGORY
        assert family.material == materials[name]
        assert 500.0 <= family.density_kg_m3 <= 8000.0


def test_the_shape_modules_use_no_benchmark_generator():
    # Built from the shape primitives only: nothing of simgrasp.objects.generators (the
    # unseen objects' code among it) is imported, lazily or not.
    folder = Path(__file__).resolve().parents[2] / "simgrasp" / "datagen" / "training_shapes"
    for path in folder.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            assert not any("generators" in n for n in names), (path.name, names)


@pytest.mark.parametrize("family", NEW_FAMILIES)
def test_instances_are_deterministic_and_vary_with_the_seed(family):
    first, again, other = _draw(family, 11)[1], _draw(family, 11)[1], _draw(family, 12)[1]
    assert mesh_sha256(first.visual) == mesh_sha256(again.visual)
    assert mesh_sha256(first.visual) != mesh_sha256(other.visual)
    sizes = np.array([_draw(family, s)[1].visual.extents for s in range(12)])
    assert np.all(sizes.max(axis=0) > 1.3 * sizes.min(axis=0))  # sizes spread on every axis


# --- every instance ---------------------------------------------------------------------------


@pytest.mark.parametrize(("family", "seed"), CASES)
def test_an_instance_is_watertight_fits_the_workspace_and_lies_on_the_table(family, seed):
    _, solid = _draw(family, seed)
    mesh = solid.visual
    assert mesh.is_watertight and mesh.volume > 0.0
    assert len(mesh.split(only_watertight=False)) == 1  # one body: every piece joins the rest
    lo, hi = mesh.bounds
    size = hi - lo
    assert max(size[0], size[1]) <= MAX_FOOTPRINT_M and size[2] <= MAX_HEIGHT_M
    assert lo[2] == pytest.approx(0.0, abs=1e-9)  # lowest vertex on the table
    np.testing.assert_allclose((lo[:2] + hi[:2]) / 2.0, 0.0, atol=1e-9)  # footprint centred
    assert 0.005 <= GENERIC_FAMILIES[family].density_kg_m3 * mesh.volume <= 1.0  # kg


@pytest.mark.parametrize(("family", "seed"), CASES)
def test_an_instance_rests_in_the_pose_it_is_made_in(family, seed):
    _, solid = _draw(family, seed)
    again = rest_stably(solid)  # already at rest: left as it is
    np.testing.assert_array_equal(again.visual.vertices, solid.visual.vertices)
    poses = mesh_resting_poses(solid.visual)
    natural = [p for p in poses if p.natural]
    assert natural, "trimesh finds no stable pose with the object's z axis up"
    # The designed pose is trimesh's most likely one, or close to it: a flat tool lands on
    # either face about as often, a box on its sides.
    assert natural[0].probability >= 0.7 * poses[0].probability


@pytest.mark.parametrize(("family", "seed"), CASES)
def test_the_collision_parts_follow_the_visual_shape(family, seed):
    _, solid = _draw(family, seed)
    visual, parts = solid.visual, solid.convex_parts
    merged = trimesh.boolean.union(parts, engine="manifold") if len(parts) > 1 else parts[0]
    assert merged.volume == pytest.approx(visual.volume, rel=0.25)
    # No part vertex lies more than 1 mm outside the visual surface, and points inside the
    # parts stick out of it by at most 5 mm (as for the benchmark's objects).
    vertices = np.vstack([p.vertices for p in parts])
    assert trimesh.proximity.signed_distance(visual, vertices).min() > -1e-3
    lo, hi = visual.bounds
    grid = lo + np.random.default_rng(0).random((3000, 3)) * (hi - lo)
    in_parts = np.zeros(len(grid), dtype=bool)
    for part in parts:
        in_parts |= _inside_convex(part, grid)
    assert trimesh.proximity.signed_distance(visual, grid[in_parts]).min() > -5e-3


# --- hinged tools -----------------------------------------------------------------------------


@pytest.mark.parametrize("seed", HINGED_SEEDS)
def test_a_hinged_tool_has_two_handles_with_a_gap_between_them(seed):
    _, solid = _draw(HINGED, seed)
    footprint = _footprint(solid.visual)
    assert isinstance(footprint, Polygon)  # one piece: the arms join at the pivot
    hull = footprint.convex_hull
    assert hull.area - footprint.area > 0.15 * hull.area  # far from convex
    # Across the handles (the tool's -x end), a line meets two separate pieces.
    (x_min, y_min, x_max, y_max) = footprint.bounds
    x = x_min + 0.1 * (x_max - x_min)
    cut = footprint.intersection(LineString([(x, y_min - 0.01), (x, y_max + 0.01)]))
    pieces = sorted(
        (min(g.coords[0][1], g.coords[-1][1]), max(g.coords[0][1], g.coords[-1][1]))
        for g in getattr(cut, "geoms", [cut])
    )
    assert len(pieces) >= 2
    gaps = [b[0] - a[1] for a, b in zip(pieces[:-1], pieces[1:], strict=True)]
    assert max(gaps) >= 0.003  # [m]
    assert pieces[0][1] < 0.0 < pieces[-1][0]  # one handle on each side of the axis


def test_a_hinged_tool_is_flat():
    for seed in HINGED_SEEDS:
        extents = _draw(HINGED, seed)[1].visual.extents
        assert extents[2] <= 0.025 and extents[2] < 0.5 * min(extents[0], extents[1])


# --- rim containers ---------------------------------------------------------------------------


def _floor_top_m(params) -> float:
    if isinstance(params, RoundContainerParams):
        return params.foot_m + params.bottom_m
    assert isinstance(params, TrayContainerParams)
    return params.bottom_m


@pytest.mark.parametrize("seed", RIM_SEEDS)
def test_a_rim_container_has_a_thin_wall(seed):
    params, solid = _draw(RIM, seed)
    # Half way between the floor and the rim band (lip, tabs: at most 5 mm deep).
    z = 0.5 * (_floor_top_m(params) + params.height_m - 0.005)
    section = solid.visual.section(plane_origin=[0.0, 0.0, z], plane_normal=[0.0, 0.0, 1.0])
    planar, _ = section.to_2D(to_2D=trimesh.transformations.translation_matrix([0, 0, -z]))
    outer = max(planar.polygons_full, key=lambda p: p.area)
    assert len(outer.interiors) >= 1  # a ring round the inside, no solid section
    inside = shapely.MultiLineString([list(ring.coords) for ring in outer.interiors])
    perimeter = outer.exterior
    samples = [perimeter.interpolate(d) for d in np.arange(0.0, perimeter.length, 0.001)]
    thickness = np.array([inside.distance(point) for point in samples])
    # Round the outline the wall is 2-5 mm thick; a tray's corners (a few of the samples) are
    # up to sqrt(2) times that from the inside.
    low, high = WALL_RANGE_M
    assert low - 1e-4 <= np.percentile(thickness, 10) <= np.median(thickness) <= high + 1e-4
    assert np.median(thickness) == pytest.approx(params.wall_m, abs=1e-4)
    assert thickness.max() <= np.sqrt(2.0) * high + 1e-4


@pytest.mark.parametrize("seed", RIM_SEEDS)
def test_a_rim_container_is_open_with_an_empty_inside(seed):
    params, solid = _draw(RIM, seed)
    visual = solid.visual
    # A ray from above at the centre passes the rim and first meets the floor, no lid.
    top = _top_heights(visual, np.zeros((1, 2)))[0]
    assert top == pytest.approx(_floor_top_m(params), abs=1e-4)
    assert top < visual.bounds[1, 2] - 0.008  # [m] deep
    cavity = np.array([[0.0, 0.0, 0.5 * (top + visual.bounds[1, 2])]])
    assert not visual.contains(cavity)[0]
    assert not any(_inside_convex(part, cavity)[0] for part in solid.convex_parts)


# --- flat tools -------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", FLAT_SEEDS)
def test_a_flat_tool_is_a_plate_with_a_thicker_handle(seed):
    params, solid = _draw(FLAT, seed)
    visual = solid.visual
    lo, hi = visual.bounds
    xs = np.arange(lo[0] + 0.00075, hi[0], 0.002)
    ys = np.arange(lo[1] + 0.00075, hi[1], 0.002)
    grid = np.array([(x, y) for x in xs for y in ys])
    top = _top_heights(visual, grid)
    top = top[np.isfinite(top)]
    blade = top.min()
    low, high = BLADE_THICKNESS_RANGE_M
    assert low - 1e-6 <= blade <= high + 1e-6
    assert blade == pytest.approx(params.blade_thickness_m, abs=1e-6)
    assert np.mean(np.abs(top - blade) < 1e-4) >= 0.1  # the plate covers much of the tool
    assert top.max() - blade >= MIN_HANDLE_STEP_M - 1e-6  # the handle is thicker
    assert top.max() == pytest.approx(params.handle_thickness_m, abs=1e-6)


# --- built instances --------------------------------------------------------------------------


@pytest.mark.parametrize("family", NEW_FAMILIES)
def test_a_built_instance_of_each_new_family_has_top_down_grasps(family, tmp_path):
    instance = TrainingInstance(f"{family}_000", family, instance_seed(3, family, 0))
    record = build_instance(instance, tmp_path, benchmark_sha256s())
    assert record["category"] == GENERIC_CATEGORY and record["family"] == family
    assert record["n_clear_candidates"] >= MIN_CLEAR_CANDIDATES
    assert (tmp_path / record["visual_mesh"]).is_file()
    assert all((tmp_path / m).is_file() for m in record["collision_meshes"])
    candidates = load_candidates(tmp_path / record["grasp_candidates"])
    config = LabelConfig()
    usable = (
        candidates.clear
        & (np.abs(candidates.axis[:, 2]) < np.sin(np.deg2rad(config.max_jaw_tilt_deg)))
        & (candidates.centre[:, 2] > config.min_centre_height_m)
        & (candidates.top_z < config.finger_reach_m)
    )
    # Graspable in the natural pose as the labels judge it: jaws level, above the table.
    assert int(usable.sum()) >= MIN_CLEAR_CANDIDATES
