"""Users' meshes that a tool, not the object, would have refused: a decomposition that
crashes falls back to the next method, a mesh with a hole or inverted normals is repaired,
and every outcome, a failure included, is prepared once and then read from the cache.

Every child process here is real (spawned, killed by a real SIGSEGV), and so are the meshes.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh

from simgrasp.analysis.report import read_trials
from simgrasp.bench.runner import run_benchmark, trial_list
from simgrasp.objects.decompose import CoacdSettings, coacd_parts
from simgrasp.objects.decomposition_chain import DEFAULT_CHAIN, DecompositionStep
from simgrasp.objects.isolated import IsolatedStepError, run_isolated
from simgrasp.objects.repair import RepairLimits, repair_mesh
from simgrasp.objects.user_meshes import MeshPreparation, load_objects_dir
from simgrasp.policies import make_policy
from tests.objects.preparation_steps import CallLog, allocate_bytes, calls, segfaulting_step


def _u_shape() -> trimesh.Trimesh:
    """A 6 x 3 x 4 cm U (two posts on a base): not convex, so it is decomposed."""
    base = trimesh.creation.box([0.06, 0.03, 0.01])
    base.apply_translation([0, 0, 0.005])
    posts = []
    for x in (-0.025, 0.025):
        post = trimesh.creation.box([0.01, 0.03, 0.03])
        post.apply_translation([x, 0, 0.025])
        posts.append(post)
    return trimesh.boolean.union([base, *posts])


def _crash_then(log: CallLog, *steps: DecompositionStep) -> MeshPreparation:
    crash = DecompositionStep("segfaulting_step", segfaulting_step, log, max_s=60.0)
    return MeshPreparation(chain=(crash, *steps))


def test_a_decomposition_that_segfaults_falls_back_and_the_mesh_is_accepted(tmp_path):
    folder = tmp_path / "meshes"
    folder.mkdir()
    _u_shape().export(folder / "holder.obj")
    log = CallLog(str(tmp_path / "calls.txt"))
    lines: list[str] = []

    assets, warnings = load_objects_dir(
        folder, cache_dir=tmp_path / "cache", preparation=_crash_then(log, *DEFAULT_CHAIN),
        progress=lines.append,
    )  # fmt: skip

    (holder,) = assets
    assert calls(log) == 1  # the step ran, in a child, and the child died
    assert holder.collision is not None and holder.collision.method == "coacd"
    assert holder.collision.parts == len(holder.collision_meshes) >= 2
    (warning,) = warnings
    assert "holder.obj: convex decomposition: segfaulting_step crashed (killed by SIGSEGV)" in (
        warning
    )
    assert f"used coacd ({holder.collision.parts} parts)" in warning
    assert lines[0].startswith("mesh 1/1 holder.obj: ") and "(coacd)" in lines[0]


def test_when_every_decomposition_but_the_hull_fails_the_hull_is_used_with_a_warning(tmp_path):
    folder = tmp_path / "meshes"
    folder.mkdir()
    _u_shape().export(folder / "holder.obj")
    log = CallLog(str(tmp_path / "calls.txt"))

    assets, warnings = load_objects_dir(
        folder, cache_dir=tmp_path / "cache", preparation=_crash_then(log, DEFAULT_CHAIN[-1])
    )

    (holder,) = assets
    assert holder.collision is not None and holder.collision.method == "convex_hull"
    assert holder.collision.parts == 1
    assert any("contact on its concave parts is approximate" in w for w in warnings)
    hull = trimesh.load(holder.collision_meshes[0], force="mesh")
    assert hull.volume == pytest.approx(_u_shape().convex_hull.volume, rel=1e-3)


def test_a_cached_failure_is_not_retried(tmp_path):
    folder = tmp_path / "meshes"
    folder.mkdir()
    _u_shape().export(folder / "holder.obj")
    trimesh.creation.box([0.05, 0.03, 0.02]).export(folder / "block.stl")
    log = CallLog(str(tmp_path / "calls.txt"))
    only_crash = _crash_then(log)  # the chain is the crashing step alone: the mesh fails
    cache = tmp_path / "cache"

    first, first_warnings = load_objects_dir(folder, cache_dir=cache, preparation=only_crash)
    lines: list[str] = []
    second, second_warnings = load_objects_dir(
        folder, cache_dir=cache, preparation=only_crash, progress=lines.append
    )

    assert [a.name for a in first] == [a.name for a in second] == ["block"]  # a box is convex
    assert calls(log) == 1  # the crash happened once, on the first run only
    refusal = "holder.obj: skipped, its convex decomposition failed with every method " + (
        "(segfaulting_step crashed (killed by SIGSEGV))"
    )
    assert any(w.endswith(refusal) for w in first_warnings)
    (cached,) = [w for w in second_warnings if "holder.obj" in w]
    assert cached.startswith(str(folder / "holder.obj") + ": skipped, its convex") and (
        "(cached: delete " in cached and "to try again)" in cached
    )
    assert lines == [f"2 meshes (2 from the cache in {cache}): 1 accepted in " + lines[0][-5:]]
    # Other settings are another preparation: the mesh is tried again.
    load_objects_dir(folder, cache_dir=cache, preparation=_crash_then(log, DEFAULT_CHAIN[-1]))
    assert calls(log) == 2


def _with_hole(mesh: trimesh.Trimesh, radius_m: float) -> trimesh.Trimesh:
    """``mesh`` without the triangles whose centres lie within ``radius_m`` of its top."""
    top = mesh.vertices[np.argmax(mesh.vertices[:, 2])]
    keep = np.linalg.norm(mesh.triangles_center - top, axis=1) > radius_m
    holed = mesh.copy()
    holed.update_faces(keep)
    holed.remove_unreferenced_vertices()
    return holed


def test_a_mesh_with_a_hole_is_repaired_with_its_volume_change_and_accepted(tmp_path):
    folder = tmp_path / "meshes"
    folder.mkdir()
    ball = trimesh.creation.icosphere(subdivisions=4, radius=0.03)
    holed = _with_hole(ball, radius_m=0.004)
    assert not holed.is_watertight
    holed.export(folder / "scan.obj")
    _with_hole(ball, radius_m=0.03).export(folder / "half.obj")  # a third of it is missing

    assets, warnings = load_objects_dir(folder, cache_dir=tmp_path / "cache")

    (scan,) = assets
    visual = trimesh.load(scan.visual_mesh, force="mesh")
    assert visual.is_watertight and visual.volume > 0
    assert visual.volume == pytest.approx(ball.volume, rel=0.01)
    (repaired,) = [w for w in warnings if "scan.obj" in w]
    assert "scan.obj: repaired: closed" in repaired and "open edges with" in repaired
    assert "volume +" in repaired  # the closed hole adds its cap's volume
    (refused,) = [w for w in warnings if "half.obj" in w]
    assert "half.obj: skipped, the mesh is not watertight" in refused
    assert "closing it is no small repair (volume" in refused


def test_inverted_normals_duplicate_vertices_and_specks_are_repaired():
    ball = trimesh.creation.icosphere(subdivisions=3, radius=0.03)
    speck = trimesh.creation.icosphere(subdivisions=1, radius=0.001)
    speck.apply_translation([0.05, 0, 0])
    inverted = trimesh.util.concatenate([ball, speck])
    inverted.invert()
    soup = inverted.triangles.reshape(-1, 3)  # every triangle with its own three vertices
    raw = trimesh.Trimesh(soup, np.arange(len(soup)).reshape(-1, 3), process=False)

    result = repair_mesh(raw, RepairLimits())

    assert result.refusal is None and result.mesh is not None
    assert result.mesh.is_watertight and result.mesh.volume == pytest.approx(ball.volume)
    assert len(result.mesh.vertices) == len(ball.vertices)
    assert result.actions == (
        f"merged {len(soup) - len(ball.vertices) - len(speck.vertices)} duplicate vertices",
        "removed 1 disconnected specks (0.1% of the area)",
        "turned its inverted normals outward",
    )


def test_two_bodies_in_one_file_are_refused_with_the_reason():
    left = trimesh.creation.box([0.03, 0.03, 0.03])
    right = left.copy()
    right.apply_translation([0.05, 0, 0])
    result = repair_mesh(trimesh.util.concatenate([left, right]))
    assert result.mesh is None
    assert result.refusal == (
        "it is 2 separate bodies (of the surface: 50%, 50%); put each object in a file of its own"
    )


def test_a_child_over_its_cpu_time_limit_is_stopped_with_the_reason():
    # sum(range(10**11)) computes for minutes; SIGXCPU ends it after 2 s of CPU time.
    message = r"^used more than 2 s of CPU time and was stopped$"
    with pytest.raises(IsolatedStepError, match=message):
        run_isolated(sum, (range(10**11),), timeout_s=120, cpu_limit_s=2.0)


def test_a_child_over_its_memory_limit_is_stopped_with_the_reason():
    message = r"^needed more than the 0.5 GiB memory it may use$"
    with pytest.raises(IsolatedStepError, match=message):
        run_isolated(allocate_bytes, (2**31,), timeout_s=60, memory_limit_bytes=2**29)


@pytest.mark.sim
@pytest.mark.slow
def test_the_fallback_used_is_in_the_row_and_in_run_json(tmp_path):
    folder = tmp_path / "meshes"
    folder.mkdir()
    _u_shape().export(folder / "holder.obj")
    log = CallLog(str(tmp_path / "calls.txt"))
    coacd_step = DecompositionStep("coacd", coacd_parts, CoacdSettings(), max_s=120.0)
    assets, _ = load_objects_dir(
        folder, cache_dir=tmp_path / "cache", preparation=_crash_then(log, coacd_step)
    )

    run_dir = tmp_path / "run"
    specs = trial_list(assets, trials=1, run_seed=0)
    run_benchmark(specs, "oracle", make_policy("oracle"), run_dir)

    (row,) = read_trials(run_dir)
    (asset,) = assets
    assert asset.collision is not None
    assert row.collision == {"method": "coacd", "parts": asset.collision.parts,
                             "seconds": asset.collision.seconds}  # fmt: skip
    (recorded,) = json.loads((run_dir / "run.json").read_text())["inputs"]["objects"]
    # run.json's inputs keep what changes rows, not how long the decomposition took (a rebuilt
    # cache must not make a resumed run's inputs differ)
    assert recorded["collision"] == {"method": "coacd", "parts": asset.collision.parts}
