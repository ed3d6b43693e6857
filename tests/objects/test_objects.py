"""The object library: assets on disk, generators, the build, and users' own meshes."""

from __future__ import annotations

import hashlib
import json
import re
import shutil

import numpy as np
import pytest
import trimesh

import simgrasp.objects as objects
from simgrasp.control.arm_scene import ArmScene
from simgrasp.errors import UserError
from simgrasp.objects import load_library, load_objects_dir
from simgrasp.objects.build import build_library, compare_libraries
from simgrasp.objects.decompose import MAX_PART_VERTICES, MAX_PARTS, convex_decomposition
from simgrasp.objects.decomposition_chain import DecompositionStep
from simgrasp.objects.deviation import MeshTolerance, mesh_deviation
from simgrasp.objects.generators import BENCHMARK_SEED, CATEGORIES, GENERATORS
from simgrasp.objects.isolated import IsolatedStepError, run_isolated
from simgrasp.objects.manifest import LIBRARY_DIR, MANIFEST_NAME, read_manifest
from simgrasp.objects.materials import DEFAULT_MATERIAL, MATERIALS
from simgrasp.objects.meshfile import mesh_sha256
from simgrasp.objects.user_meshes import MeshPreparation
from simgrasp.sim.depth_sensor import sense
from simgrasp.sim.world import WorldConfig
from tests import native_steps
from tests.objects.preparation_steps import CallLog, segfaulting_step

#: The paper's objects (Robotic Experiments), by split and category.
PAPER_OBJECTS = {
    "familiar": {
        "fruits": {"banana", "apple", "orange"},
        "tools": {"scissors", "screwdriver", "tape"},
        "containers": {"colorful_box", "cup", "bowl"},
        "others": {"glasses", "stapler", "spoon"},
    },
    "unseen": {
        "fruits": {"peach", "pear", "avocado"},
        "tools": {"wrench", "pliers", "electroprobe"},
        "containers": {"ice_cube_tray", "spectacle_case", "glass"},
        "others": {"wrist_developer", "push_up_bar", "table_tennis_bat"},
    },
}
ALL_NAMES = sorted(n for cats in PAPER_OBJECTS.values() for names in cats.values() for n in names)
LIBRARY = load_library()


def _meshes(name: str) -> tuple[trimesh.Trimesh, list[trimesh.Trimesh]]:
    asset = LIBRARY.get(name)
    visual = trimesh.load(asset.visual_mesh, force="mesh")
    return visual, [trimesh.load(p, force="mesh") for p in asset.collision_meshes]


def _inside_convex(part: trimesh.Trimesh, points: np.ndarray) -> np.ndarray:
    """(N,) whether each point is inside the convex ``part`` (half-space test)."""
    offsets = points[:, None, :] - part.triangles[None, :, 0, :]  # (N, F, 3)
    return np.all(np.einsum("nfk,fk->nf", offsets, part.face_normals) <= 1e-9, axis=1)


def test_every_public_name_imports():
    for name in objects.__all__:
        assert getattr(objects, name) is not None


def test_library_holds_the_papers_objects_in_their_categories_and_splits():
    assert sorted(LIBRARY.names()) == ALL_NAMES
    for split, categories in PAPER_OBJECTS.items():
        assert len(LIBRARY.select(split)) == 12
        for category, names in categories.items():
            got = {a.name for a in LIBRARY.assets if a.split == split and a.category == category}
            assert got == names
    assert LIBRARY.categories() == list(CATEGORIES)
    assert set(GENERATORS) == set(ALL_NAMES)


@pytest.mark.parametrize("name", ALL_NAMES)
def test_object_meshes_match_the_manifest_and_the_object_frame(name):
    asset = LIBRARY.get(name)
    visual, parts = _meshes(name)
    assert visual.is_watertight and visual.volume > 0
    assert len(visual.faces) <= 5000
    lo, hi = visual.bounds
    np.testing.assert_allclose(hi - lo, asset.size_m, atol=1e-3)
    assert lo[2] == pytest.approx(0.0, abs=1e-6)  # lowest vertex at z = 0
    np.testing.assert_allclose((lo[:2] + hi[:2]) / 2, 0.0, atol=1e-6)  # footprint centred
    assert asset.mass_kg > 0 and asset.material in MATERIALS
    assert 0.005 <= asset.mass_kg <= 1.0
    assert all(0.0 <= c <= 1.0 for c in asset.rgba)
    assert 1 <= len(parts) <= MAX_PARTS
    for part in parts:
        assert part.is_watertight and len(part.vertices) <= MAX_PART_VERTICES
        # Convex up to the files' 1 um rounding: its hull adds (almost) no volume.
        assert part.convex_hull.volume == pytest.approx(part.volume, rel=1e-3)


@pytest.mark.parametrize("name", ALL_NAMES)
def test_collision_parts_follow_the_visual_shape(name):
    visual, parts = _meshes(name)
    merged = parts[0] if len(parts) == 1 else trimesh.boolean.union(parts, engine="manifold")
    assert merged.volume == pytest.approx(visual.volume, rel=0.25)
    # No part vertex lies more than 1 mm outside the visual surface (inside is fine: parts
    # overlap where pieces join).
    vertices = np.vstack([p.vertices for p in parts])
    assert trimesh.proximity.signed_distance(visual, vertices).min() > -1e-3
    # Points inside the parts stick out of the visual mesh by at most 5 mm (a single hull
    # of a cup or a tray would fill its cavity by centimetres).
    rng = np.random.default_rng(0)
    lo, hi = visual.bounds
    grid = lo + rng.random((3000, 3)) * (hi - lo)
    in_parts = np.zeros(len(grid), dtype=bool)
    for part in parts:
        in_parts |= _inside_convex(part, grid)
    depth = trimesh.proximity.signed_distance(visual, grid[in_parts])  # > 0 inside
    assert depth.min() > -5e-3


@pytest.mark.parametrize("name", ["cup", "bowl", "ice_cube_tray", "scissors", "pliers", "glasses"])
def test_non_convex_objects_have_several_collision_parts(name):
    assert len(LIBRARY.get(name).collision_meshes) >= 2


@pytest.mark.parametrize("name", ["cup", "bowl", "glass"])
def test_vessel_cavity_is_empty_in_collision(name):
    visual, parts = _meshes(name)
    top = visual.vertices[visual.vertices[:, 2] > visual.bounds[1, 2] - 1e-6]  # the rim ring
    cavity = np.array([[*top[:, :2].mean(axis=0), 0.6 * visual.bounds[1, 2]]])
    assert visual.convex_hull.contains(cavity)[0]  # one hull would fill it ...
    assert not visual.contains(cavity)[0]  # ... but it is the empty inside
    assert not any(_inside_convex(p, cavity)[0] for p in parts)


def test_ice_cube_tray_cells_are_empty_in_collision():
    visual, parts = _meshes("ice_cube_tray")
    # The centre of the first cell: half a cell (plus the outer wall) in from a corner.
    lo, hi = visual.bounds
    cell = GENERATORS["ice_cube_tray"].default_params.cell_m
    point = np.array([[lo[0] + 0.003 + cell / 2, lo[1] + 0.003 + cell / 2, hi[2] * 0.6]])
    assert not visual.contains(point)[0]
    assert not any(_inside_convex(p, point)[0] for p in parts)


@pytest.mark.parametrize("name", ALL_NAMES)
def test_generators_are_deterministic_and_vary_with_the_seed(name):
    generator = GENERATORS[name]
    first = generator.generate(np.random.default_rng(7))
    again = generator.generate(np.random.default_rng(7))
    other = generator.generate(np.random.default_rng(8))
    assert mesh_sha256(first.visual) == mesh_sha256(again.visual)
    assert mesh_sha256(first.visual) != mesh_sha256(other.visual)
    assert first.visual.is_watertight and other.visual.is_watertight
    benchmark = mesh_sha256(generator.benchmark_instance().visual)
    assert benchmark not in {mesh_sha256(first.visual), mesh_sha256(other.visual)}


def test_committed_meshes_are_the_files_the_manifest_names():
    # The committed files are the benchmark; their hashes hold on every machine.
    for record in read_manifest():
        data = (LIBRARY_DIR / record["visual_mesh"]).read_bytes()
        assert hashlib.sha256(data).hexdigest() == record["visual_sha256"], record["name"]
        assert record["seed"] == BENCHMARK_SEED


@pytest.mark.slow
def test_rebuilt_library_matches_the_committed_one_as_geometry(tmp_path):
    # Byte equality does not hold across CPUs (flat regions are triangulated differently);
    # the surface, the bounds and the volume do, within MeshTolerance.
    build_library(tmp_path)
    deviations = compare_libraries(tmp_path)
    assert len(deviations) == sum(1 + len(r["collision_meshes"]) for r in read_manifest())
    outside = [d for d in deviations if not MeshTolerance().accepts(d.deviation)]
    assert outside == []


@pytest.mark.slow
def test_build_is_byte_for_byte_deterministic_on_one_machine(tmp_path):
    first, second = tmp_path / "first", tmp_path / "second"
    build_library(first)
    build_library(second)
    files = sorted(p.relative_to(first) for p in first.rglob("*") if p.is_file())
    assert len(files) == 1 + sum(1 + len(r["collision_meshes"]) for r in read_manifest())
    for file in files:
        assert (first / file).read_bytes() == (second / file).read_bytes(), file


def test_mesh_deviation_of_a_shifted_and_a_retriangulated_box():
    box = trimesh.creation.box([0.04, 0.03, 0.02])
    shifted = box.copy().apply_translation([1e-4, 0.0, 0.0])
    deviation = mesh_deviation(shifted, box)
    # The far x faces are 0.1 mm apart; every other sampled point is closer than that.
    assert deviation.surface_m == pytest.approx(1e-4, rel=1e-6)
    assert deviation.bounds_m == pytest.approx(1e-4, rel=1e-6)
    assert deviation.volume_rel == pytest.approx(0.0, abs=1e-12)
    assert not MeshTolerance().accepts(deviation)
    # The same surface in other triangles (each face split in four) deviates by nothing.
    finer = box.subdivide()
    assert len(finer.faces) == 4 * len(box.faces)
    same = mesh_deviation(finer, box)
    assert same.surface_m < 1e-12 and MeshTolerance().accepts(same)


def test_compare_libraries_rejects_a_changed_record(tmp_path):
    shutil.copytree(LIBRARY_DIR, tmp_path / "library")
    manifest = json.loads((tmp_path / "library" / MANIFEST_NAME).read_text())
    manifest["objects"][3]["mass_kg"] += 0.001
    (tmp_path / "library" / MANIFEST_NAME).write_text(json.dumps(manifest))
    with pytest.raises(ValueError, match=r"scissors: .* differs in \['mass_kg'\]"):
        compare_libraries(tmp_path / "library")


def test_library_paths_do_not_depend_on_the_working_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    library = load_library()
    assert all(a.visual_mesh.is_absolute() and a.visual_mesh.is_file() for a in library.assets)


def test_select_and_get():
    assert [a.name for a in LIBRARY.select("banana,wrench")] == ["banana", "wrench"]
    assert len(LIBRARY.select("all")) == 24
    assert {a.name for a in LIBRARY.select("fruits")} >= {"banana", "peach"}
    assert LIBRARY.get("glass").transparent and LIBRARY.get("glass").rgba[3] < 0.5
    with pytest.raises(UserError, match="unknown object 'bananna'.*banana, apple"):
        LIBRARY.select("bananna")
    with pytest.raises(UserError, match="unknown object 'x'.*wrench"):
        LIBRARY.get("x")
    with pytest.raises(UserError, match="no objects selected"):
        LIBRARY.select(" , ")


# --- users' own meshes ---------------------------------------------------------------------


def _u_shape() -> trimesh.Trimesh:
    """A 6 x 4 x 4 cm block with a 4 x 4 x 3 cm slot cut from its top: not convex."""
    block = trimesh.creation.box([0.06, 0.04, 0.04])
    slot = trimesh.creation.box([0.04, 0.05, 0.03])
    slot.apply_translation([0.0, 0.0, 0.02])
    return block.difference(slot, engine="manifold")


def test_convex_decomposition_splits_a_u_shape():
    mesh = _u_shape()
    parts = convex_decomposition(mesh)
    assert 2 <= len(parts) <= MAX_PARTS
    assert all(len(p.vertices) <= MAX_PART_VERTICES and p.is_convex for p in parts)
    merged = trimesh.boolean.union(parts, engine="manifold")
    assert merged.volume == pytest.approx(mesh.volume, rel=0.25)
    gap = np.array([[0.0, 0.0, 0.01]])  # inside the slot
    assert not any(_inside_convex(p, gap)[0] for p in parts)


def test_convex_decomposition_keeps_a_convex_mesh_whole():
    box = trimesh.creation.box([0.05, 0.03, 0.02])
    (part,) = convex_decomposition(box)
    assert part.volume == pytest.approx(box.volume)


def test_load_objects_dir_missing_folder(tmp_path):
    with pytest.raises(UserError, match="does not exist"):
        load_objects_dir(tmp_path / "nope", cache_dir=tmp_path / "cache")


def test_load_objects_dir_empty_folder(tmp_path):
    (tmp_path / "notes.txt").write_text("no meshes here")
    with pytest.raises(UserError, match=r"holds no meshes: put \.obj or \.stl files"):
        load_objects_dir(tmp_path, cache_dir=tmp_path / "cache")


def test_load_objects_dir_keeps_good_meshes_and_warns_about_the_rest(tmp_path):
    folder = tmp_path / "meshes"
    (folder / "toys").mkdir(parents=True)
    trimesh.creation.box([0.05, 0.03, 0.02]).export(folder / "block.stl")
    trimesh.creation.box([50.0, 30.0, 20.0]).export(folder / "toys" / "block_mm.obj")
    _u_shape().export(folder / "toys" / "holder.obj")
    open_box = trimesh.creation.box([0.04, 0.04, 0.04])
    open_box.update_faces(np.arange(len(open_box.faces)) != 0)
    open_box.export(folder / "leaky.obj")
    trimesh.creation.box([0.2, 0.15, 0.05]).export(folder / "crate.stl")
    (folder / "broken.obj").write_text("this is not a mesh\n")

    assets, warnings = load_objects_dir(folder, cache_dir=tmp_path / "cache")

    by_name = {a.name: a for a in assets}
    assert set(by_name) == {"block", "block_mm", "holder"}
    assert by_name["block"].category == "custom" and by_name["holder"].category == "toys"
    assert all(a.split == "custom" and a.material == DEFAULT_MATERIAL for a in assets)
    np.testing.assert_allclose(by_name["block_mm"].size_m, [0.05, 0.03, 0.02], atol=1e-6)
    # 500 kg/m^3 x 30 cm^3 = 15 g, clamped to the 20 g minimum.
    assert by_name["block"].mass_kg == pytest.approx(0.02)
    assert len(by_name["holder"].collision_meshes) >= 2
    text = "\n".join(warnings)
    assert "leaky.obj: skipped, the mesh is not watertight" in text
    assert "crate.stl: skipped, too big for the gripper" in text and "15.0 cm" in text
    assert "block_mm.obj: bounding box diagonal over 2 m, assuming millimetres" in text
    assert "broken.obj: skipped" in text
    for asset in assets:
        mesh = trimesh.load(asset.visual_mesh, force="mesh")
        assert mesh.bounds[0, 2] == pytest.approx(0.0, abs=1e-6)

    again, _ = load_objects_dir(folder, cache_dir=tmp_path / "cache")  # from the cache
    assert [a.visual_mesh for a in again] == [a.visual_mesh for a in assets]


def test_load_objects_dir_with_nothing_usable(tmp_path):
    trimesh.creation.box([0.3, 0.3, 0.3]).export(tmp_path / "huge.stl")
    with pytest.raises(UserError, match="no usable mesh.*too big for the gripper"):
        load_objects_dir(tmp_path, cache_dir=tmp_path / "cache")


def _bottle_and_block(folder, properties: object) -> None:
    """A 5 x 12 cm cylinder (``bottle``), a box (``block``) and ``objects.json``."""
    folder.mkdir(parents=True, exist_ok=True)
    bottle = trimesh.creation.cylinder(radius=0.025, height=0.12, sections=32)
    bottle.export(folder / "bottle.obj")
    trimesh.creation.box([0.05, 0.03, 0.02]).export(folder / "block.stl")
    (folder / "objects.json").write_text(json.dumps(properties))


@pytest.mark.sim
def test_objects_json_makes_a_users_mesh_transparent_glass(tmp_path):
    folder = tmp_path / "meshes"
    _bottle_and_block(folder, {"bottle": {"material": "glass", "transparent": True}})
    assets, _ = load_objects_dir(folder, cache_dir=tmp_path / "cache")
    by_name = {a.name: a for a in assets}
    bottle, block = by_name["bottle"], by_name["block"]
    assert bottle.transparent and bottle.material == "glass" and bottle.rgba[3] < 1.0
    assert not block.transparent and block.material == DEFAULT_MATERIAL
    # The Kinect-like sensor returns no depth on the bottle.
    scene = ArmScene(bottle, WorldConfig())
    try:
        scene.world.reset()
        scene.world.spawn_object(np.random.default_rng(0))
        frame = scene.camera.capture(scene.world.data)
        depth = sense(frame, scene.world, "kinect", np.random.default_rng(0))
        on_bottle = np.isin(frame.geom_ids, list(scene.world.objects[0].geom_ids))
        assert on_bottle.sum() > 500
        assert not np.isfinite(depth[on_bottle]).any()
        assert np.isfinite(depth[~on_bottle]).mean() > 0.9
    finally:
        scene.close()


@pytest.mark.parametrize(
    "properties, message",
    [
        ({"jug": {"transparent": True}}, "'jug': no mesh of that name; meshes: block, bottle"),
        ({"bottle": {"colour": "red"}}, "unknown key 'colour'; keys: material, transparent"),
        ({"bottle": {"material": "crystal"}}, "unknown material 'crystal'; valid materials: glass"),
        ({"bottle": {"transparent": "yes"}}, "transparent must be true or false"),
        (["bottle"], "must map mesh names to objects"),
    ],
)
def test_objects_json_is_refused_with_its_mistake(tmp_path, properties, message):
    _bottle_and_block(tmp_path, properties)
    with pytest.raises(UserError, match=re.escape(message)):
        load_objects_dir(tmp_path, cache_dir=tmp_path / "cache")


def _write_obj(path, vertices, faces) -> None:
    lines = [f"v {x} {y} {z}" for x, y, z in vertices] + [f"f {a} {b} {c}" for a, b, c in faces]
    path.write_text("\n".join(lines) + "\n")


def test_degenerate_nan_tiny_and_garbled_meshes_are_refused_with_their_reasons(tmp_path):
    folder = tmp_path / "meshes"
    folder.mkdir()
    trimesh.creation.box([0.05, 0.03, 0.02]).export(folder / "good.stl")
    trimesh.creation.box([0.001, 0.001, 0.001]).export(folder / "tiny.stl")
    box = trimesh.creation.box([0.05, 0.03, 0.02])
    vertices = box.vertices.copy()
    vertices[0, 0] = np.nan
    _write_obj(folder / "nan.obj", vertices, box.faces + 1)
    # A closed, watertight sheet 1 um thick: it passes every mesh check but has no volume.
    trimesh.creation.box([0.05, 0.03, 1e-6]).export(folder / "flat.stl")
    (folder / "garbled.stl").write_bytes(bytes(range(256)) * 3)

    assets, warnings = load_objects_dir(folder, cache_dir=tmp_path / "cache")

    assert [a.name for a in assets] == ["good"]
    text = "\n".join(warnings)
    assert "tiny.stl: skipped, too small to grasp: its largest side is 1.0 mm" in text
    assert "nan.obj: skipped, it has NaN or infinite vertex coordinates" in text
    assert "flat.stl: skipped, it encloses no volume to simulate" in text
    assert "garbled.stl: skipped, cannot read it as a mesh" in text
    assert "charset" not in text


def test_isolated_steps_return_or_say_how_they_crashed():
    assert run_isolated(native_steps.add, (2, 3), timeout_s=60) == 5
    with pytest.raises(IsolatedStepError, match=r"^crashed \(killed by SIGSEGV\)$"):
        run_isolated(native_steps.segfault, (), timeout_s=60)
    with pytest.raises(IsolatedStepError, match=r"^took longer than 3 s and was stopped$"):
        run_isolated(native_steps.sleep_forever, (), timeout_s=3)
    with pytest.raises(IsolatedStepError, match=r"^failed \(ValueError: no parts\)$"):
        run_isolated(native_steps.fail, ("no parts",), timeout_s=60)


def test_a_mesh_every_decomposition_fails_on_is_skipped_and_the_others_kept(tmp_path):
    folder = tmp_path / "meshes"
    folder.mkdir()
    trimesh.creation.box([0.05, 0.03, 0.02]).export(folder / "block.stl")
    _u_shape().export(folder / "holder.obj")
    lines: list[str] = []
    crash = DecompositionStep("crashing", segfaulting_step, CallLog(str(tmp_path / "log")), 60.0)
    preparation = MeshPreparation(chain=(crash,))  # a chain of one step, which crashes

    assets, warnings = load_objects_dir(
        folder, cache_dir=tmp_path / "cache", preparation=preparation, progress=lines.append
    )

    assert [a.name for a in assets] == ["block"]  # a box is convex: its hull, no decomposition
    assert any(
        "holder.obj: skipped, its convex decomposition failed with every method (crashing "
        "crashed (killed by SIGSEGV))" in w
        for w in warnings
    )
    assert [line.split(":")[0] for line in lines[:2]] == [
        "mesh 1/2 block.stl",
        "mesh 2/2 holder.obj",
    ]
    assert "1 convex parts (convex)" in lines[0] and "skipped" in lines[1]
    assert lines[2].startswith("2 meshes (0 from the cache in ")


def test_a_mesh_that_would_topple_as_given_is_turned_onto_a_stable_pose(tmp_path):
    folder = tmp_path / "meshes"
    folder.mkdir()
    cone = trimesh.creation.cone(radius=0.03, height=0.06)  # base on z = 0, apex up
    upside_down = cone.copy()
    upside_down.apply_transform(trimesh.transformations.rotation_matrix(np.pi, [1, 0, 0]))
    cone.export(folder / "cone.obj")
    upside_down.export(folder / "balanced_on_its_tip.obj")

    assets, warnings = load_objects_dir(folder, cache_dir=tmp_path / "cache")

    by_name = {a.name: a for a in assets}
    text = "\n".join(warnings)
    assert "balanced_on_its_tip.obj: it does not rest stably z up as given" in text
    assert "cone.obj" not in text  # resting on its base is stable: kept as given
    np.testing.assert_allclose(by_name["cone"].size_m, [0.06, 0.06, 0.06], atol=1e-3)
    turned = trimesh.load(by_name["balanced_on_its_tip"].visual_mesh, force="mesh")
    # now it rests on its base (the cone's most likely pose) or its side, not on the tip:
    # the lowest 2 mm of the mesh hold more than a point's worth of vertices
    low = turned.vertices[turned.vertices[:, 2] < 0.002]
    assert np.ptp(low[:, 0]) > 0.02 or np.ptp(low[:, 1]) > 0.02
