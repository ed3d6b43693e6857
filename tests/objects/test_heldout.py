"""The held-out evaluation set: every kind's meshes are solids that fit the gripper, lie in the
object frame, pass the ``--objects-dir`` checks, and are deterministic and varied."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from simgrasp.objects.decomposition_chain import DEFAULT_CHAIN
from simgrasp.objects.generators.heldout import HELDOUT_KINDS, generate_heldout_set, main
from simgrasp.objects.meshfile import write_obj
from simgrasp.objects.user_meshes import MeshPreparation, load_objects_dir

SEEDS = (0, 1, 2)
KINDS = list(HELDOUT_KINDS)


@pytest.fixture(scope="module")
def meshes() -> dict[tuple[str, int], trimesh.Trimesh]:
    """One mesh per kind and seed, drawn once for the module."""
    return {
        (kind, seed): make(np.random.default_rng(seed))
        for kind, make in HELDOUT_KINDS.items()
        for seed in SEEDS
    }


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("kind", KINDS)
def test_mesh_is_a_solid_in_the_object_frame_that_fits_the_gripper(meshes, kind, seed):
    mesh = meshes[kind, seed]
    lo, hi = mesh.bounds
    assert mesh.is_watertight and mesh.body_count == 1
    assert mesh.volume > 0.0
    assert abs(lo[2]) <= 1e-9
    assert np.all(np.abs((lo[:2] + hi[:2]) / 2) <= 1e-3)
    assert min(mesh.extents[:2]) <= 0.09
    assert min(mesh.extents[:2]) >= 0.015
    min_height_m = 0.0025 if kind == "thin_plate" else 0.015
    assert mesh.extents[2] >= min_height_m
    assert max(mesh.extents) <= 0.18


def test_every_mesh_passes_the_user_mesh_checks(meshes, tmp_path):
    folder = tmp_path / "objects"
    for (kind, seed), mesh in meshes.items():
        (folder / kind).mkdir(parents=True, exist_ok=True)
        write_obj(mesh, folder / kind / f"{kind}_{seed}.obj")

    hull_only = MeshPreparation(chain=DEFAULT_CHAIN[-1:])  # the slow CoACD is not under test
    assets, warnings = load_objects_dir(folder, cache_dir=tmp_path / "cache", preparation=hull_only)

    # the only warnings: blobs that would topple as generated are turned onto a stable pose,
    # and concave ones get the hull (the only step of this chain)
    expected = ("turned onto its most likely stable pose", "its collision shape is its convex hull")
    assert all(any(phrase in w for phrase in expected) for w in warnings)
    assert sorted((a.category, a.name) for a in assets) == sorted(
        (kind, f"{kind}_{seed}") for kind, seed in meshes
    )


@pytest.mark.parametrize("kind", KINDS)
def test_each_kind_makes_distinct_shapes(meshes, kind):
    volumes_cm3 = {round(meshes[kind, seed].volume * 1e6, 3) for seed in SEEDS}
    assert len(volumes_cm3) == len(SEEDS)


def test_the_same_seed_gives_the_same_set():
    first, again = generate_heldout_set(0, 2), generate_heldout_set(0, 2)
    assert list(first) == KINDS
    for kind in KINDS:
        assert len(first[kind]) == 2
        for a, b in zip(first[kind], again[kind], strict=True):
            np.testing.assert_array_equal(a.vertices, b.vertices)
            np.testing.assert_array_equal(a.faces, b.faces)


def test_each_mesh_has_its_own_seed_sequence():
    # SeedSequence([seed, kind, i]): a mesh does not depend on how many others are drawn,
    # and another set seed gives other meshes.
    one, two, other = (
        generate_heldout_set(0, 1),
        generate_heldout_set(0, 2),
        generate_heldout_set(1, 1),
    )
    for kind in KINDS:
        np.testing.assert_array_equal(one[kind][0].vertices, two[kind][0].vertices)
        assert one[kind][0].volume != other[kind][0].volume
        assert two[kind][0].volume != two[kind][1].volume


def test_main_writes_one_sub_folder_per_kind(tmp_path, capsys):
    out = tmp_path / "heldout"

    assert main(["--out", str(out), "--seed", "3", "--per-kind", "1"]) == 0

    lines = capsys.readouterr().out.splitlines()
    assert [line.split(":")[0] for line in lines] == [f"{k}/{k}_0.obj" for k in KINDS]
    assert all("watertight yes" in line and "cm^3" in line for line in lines)
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*.obj")) == sorted(
        f"{k}/{k}_0.obj" for k in KINDS
    )


@pytest.mark.parametrize(
    "arguments",
    [["--per-kind", "0"], ["--seed", "-1"], ["--per-kind", "two"], ["--colour", "red"]],
)
def test_bad_arguments_are_an_argparse_error_that_creates_nothing(tmp_path, capsys, arguments):
    out = tmp_path / "heldout"

    with pytest.raises(SystemExit) as stop:
        main(["--out", str(out), *arguments])

    assert stop.value.code == 2
    assert "usage:" in capsys.readouterr().err
    assert not out.exists()


def test_an_out_that_is_a_file_is_an_argparse_error(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")

    with pytest.raises(SystemExit) as stop:
        main(["--out", str(blocker / "heldout")])

    assert stop.value.code == 2
    assert "is a file, not a folder" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_main_removes_stale_meshes_of_a_larger_set(tmp_path, capsys):
    out = tmp_path / "heldout"
    main(["--out", str(out), "--per-kind", "2"])
    kept = out / "star_blob" / "notes.txt"
    kept.write_text("mine")

    main(["--out", str(out), "--per-kind", "1"])

    assert sorted(p.name for p in (out / "star_blob").iterdir()) == ["notes.txt", "star_blob_0.obj"]
    capsys.readouterr()


def test_a_missing_out_is_an_argparse_error_that_creates_nothing(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)

    with pytest.raises(SystemExit) as stop:
        main(["--seed", "1"])

    assert stop.value.code == 2
    assert "--out" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
