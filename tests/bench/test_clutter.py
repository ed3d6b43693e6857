"""The clutter protocol, simulated for real: placement, the scene loop and its ending rules,
the run folder, and the rewinding the oracle's verification relies on."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from simgrasp.analysis.report import read_trials
from simgrasp.bench.clutter import SceneSpec, run_clutter_benchmark, run_scene, scene_list
from simgrasp.bench.protocol import get_protocol
from simgrasp.bench.run_folder import FolderMode
from simgrasp.bench.runner import protocol_calibration
from simgrasp.bench.trial import TrialConfig, target_object
from simgrasp.control import build_arm_world
from simgrasp.control.arm_scene import ArmScene
from simgrasp.control.execution import execute_grasp
from simgrasp.grasp.pose import GraspPose
from simgrasp.grasp.rectangle import Detections
from simgrasp.policies import make_policy
from simgrasp.sim.clutter import ClutterConfig, in_scene, place_objects
from simgrasp.sim.world import WorldConfig
from tests.helpers import box_asset

pytestmark = pytest.mark.sim


def _boxes(tmp_path, sizes):
    return [
        replace(box_asset(tmp_path / f"box{i}", size, 0.1), name=f"box_{i}")
        for i, size in enumerate(sizes)
    ]


SMALL = [(0.05, 0.04, 0.04), (0.045, 0.045, 0.05), (0.06, 0.04, 0.035)]


@pytest.fixture()
def small_boxes(tmp_path):
    for i in range(len(SMALL)):
        (tmp_path / f"box{i}").mkdir()
    return _boxes(tmp_path, SMALL)


def _object_contacts(world) -> int:
    """Contacts between two different objects (an independent count over MuJoCo's list)."""
    body_of = {g: i for i, body in enumerate(world.objects) for g in body.geom_ids}
    pairs = world.data.contact.geom[: world.data.ncon]
    return sum(1 for a, b in pairs if a in body_of and b in body_of and body_of[a] != body_of[b])


def test_packed_objects_stand_apart_upright_and_piled_objects_fall_in_any_orientation(
    small_boxes,
):
    scene = ArmScene(small_boxes, WorldConfig())
    world = scene.world
    placed = place_objects(world, ClutterConfig("packed"), np.random.default_rng(1))
    assert placed == [0, 1, 2]
    assert _object_contacts(world) == 0
    centre, half = np.array(world.config.workspace_center_m), world.config.workspace_size_m / 2
    for body in world.objects:
        xyz = world.data.qpos[body.qpos][:3]
        assert np.all(np.abs(xyz[:2] - centre) <= half)
        assert abs(xyz[2] - world.table_height_m) < 0.003  # upright on the table, settled
    tilted = 0
    for seed in range(4):
        placed = place_objects(world, ClutterConfig("pile"), np.random.default_rng(seed))
        assert all(in_scene(world, i, 0.03) for i in placed)
        for index in placed:
            world.focus(index)
            tilted += world.T_world_object()[2, 2] < np.cos(np.deg2rad(30))
        assert max(np.abs(world.object_speed())) < 0.05  # settled
    assert tilted >= 4  # dropped in any of their stable poses: many rest on another face
    scene.close()


def test_a_scene_grasped_by_the_oracle_ends_cleared_each_success_removing_its_target(
    small_boxes,
):
    config = TrialConfig(protocol=get_protocol("clutter"), clutter=ClutterConfig("packed"))
    spec = SceneSpec("packed", 0, 7, tuple(small_boxes))
    calibration = protocol_calibration(config, 0)
    result = run_scene(spec, "oracle", make_policy("oracle"), calibration, config)
    rows = result.rows
    assert result.skipped is None
    scenes = [r.scene for r in rows]
    assert scenes[-1]["ended"] == "cleared" and all(s["ended"] is None for s in scenes[:-1])
    assert result.cleared == 3
    for row in rows:
        if row.success:  # a verified rectangle, executed from the rewound state: it holds
            assert row.scene["removed"] == row.object
    on_table = [len(s["on_table"]) for s in scenes]
    assert on_table[0] == 3 and on_table == sorted(on_table, reverse=True)
    assert [s["attempt"] for s in scenes] == list(range(len(rows)))


def _nothing(view, rng) -> Detections:
    return Detections.empty()


def test_a_scene_ends_after_two_failures_in_a_row(small_boxes):
    config = TrialConfig(protocol=get_protocol("clutter"), clutter=ClutterConfig("pile"))
    spec = SceneSpec("pile", 0, 3, tuple(small_boxes))
    calibration = protocol_calibration(config, 0)
    rows = run_scene(spec, "nothing", _nothing, calibration, config).rows
    assert [r.failure.value for r in rows] == ["no_candidate", "no_candidate"]
    assert rows[-1].scene["ended"] == "failures"
    assert all(r.object == "none" for r in rows)


def test_a_scene_whose_objects_cannot_be_placed_is_skipped_with_a_warning(tmp_path, capsys):
    for i in range(3):
        (tmp_path / f"box{i}").mkdir()
    wide = _boxes(tmp_path, [(0.26, 0.26, 0.03)] * 3)  # one fits the 30 cm workspace, not 3
    config = TrialConfig(protocol=get_protocol("clutter"), clutter=ClutterConfig("packed"))
    specs = [SceneSpec("packed", 0, 1, tuple(wide))]
    summary = run_clutter_benchmark(
        specs, "oracle", make_policy("oracle"), tmp_path / "run", config
    )
    assert "scene packed-000 skipped: only 1 of 3 objects" in capsys.readouterr().err
    assert summary["overall"]["trials"] == 0


def test_scene_lists_are_seeded_and_draw_three_to_six_objects(small_boxes):
    config = ClutterConfig()
    first = scene_list(small_boxes * 3, 8, 0, config)
    assert [s.seed for s in first] == [s.seed for s in scene_list(small_boxes * 3, 8, 0, config)]
    assert [s.seed for s in first] != [s.seed for s in scene_list(small_boxes * 3, 8, 1, config)]
    assert all(3 <= len(s.assets) <= 6 for s in first)
    assert len({len(s.assets) for s in first}) > 1


def test_a_clutter_run_writes_attempt_rows_and_resumes_by_scene(small_boxes, tmp_path):
    config = TrialConfig(protocol=get_protocol("clutter"), clutter=ClutterConfig("packed"))
    specs = [SceneSpec("packed", i, 11 + i, tuple(small_boxes)) for i in range(2)]
    run_dir = tmp_path / "run"
    first = specs[:1]
    run_clutter_benchmark(first, "pca", make_policy("pca"), run_dir, config)
    rows_before = read_trials(run_dir)
    # a resumed run with the same inputs keeps the finished scene and adds nothing
    summary = run_clutter_benchmark(
        first, "pca", make_policy("pca"), run_dir, config, mode=FolderMode.RESUME
    )
    rows = read_trials(run_dir)
    assert rows == rows_before
    assert {r.scene["id"] for r in rows} == {"packed-000"}
    assert summary["objects"] == 3
    assert summary["cleared"] == sum(r.success for r in rows)
    assert len({r.key for r in rows}) == len(rows)
    written = json.loads((run_dir / "summary.json").read_text())
    assert written["scenes"]["packed-000"]["attempts"] == len(rows)
    assert "| packed-000 | 3 |" in (run_dir / "table.md").read_text()


def test_a_rewound_world_repeats_an_execution_exactly(small_boxes):
    world = build_arm_world(small_boxes[:1])
    world.reset()
    world.spawn_object(np.random.default_rng(0))
    position, _ = world.object_pose()
    top = position + np.array([0.0, 0.0, 0.04])
    x_axis = world.T_world_object()[:3, 0]  # across the box's 5 cm side
    grasp = GraspPose(top, np.array([0.0, 0.0, -1.0]), x_axis, 0.07)
    before = world.snapshot()
    first = execute_grasp(world, grasp, world.table_height_m)
    after_first = world.data.qpos.copy()
    world.restore(before)
    assert np.array_equal(world.object_pose()[0], position)
    second = execute_grasp(world, grasp, world.table_height_m)
    assert first.success == second.success and first.success
    assert np.array_equal(world.data.qpos, after_first)


def test_the_target_is_the_object_most_seen_inside_the_rectangle(small_boxes):
    scene = ArmScene(small_boxes, WorldConfig())
    world = scene.world
    placed = place_objects(world, ClutterConfig("packed"), np.random.default_rng(1))
    frame = scene.camera.capture(world.data)
    for index in placed:
        pixels = np.argwhere(np.isin(frame.geom_ids, list(world.objects[index].geom_ids)))
        row, col = pixels.mean(axis=0)
        rect = np.array([col, row, 6.0, 6.0, 0.0])
        assert target_object(rect, frame, world, placed, np.zeros(3)) == index
    # a rectangle on bare table: the object nearest the grasp point
    xy = world.data.qpos[world.objects[2].qpos][:2]
    empty = np.array([2.0, 2.0, 2.0, 2.0, 0.0])
    assert target_object(empty, frame, world, placed, np.array([xy[0], xy[1], 0.0])) == 2
    scene.close()


def test_a_clutter_run_saves_a_picture_per_attempt_and_its_index(small_boxes, tmp_path):
    config = TrialConfig(protocol=get_protocol("clutter"), clutter=ClutterConfig("packed"))
    specs = [SceneSpec("packed", 0, 11, tuple(small_boxes))]
    run_dir = tmp_path / "run"
    run_clutter_benchmark(specs, "pca", make_policy("pca"), run_dir, config, save_media=True)
    rows = read_trials(run_dir)
    assert [r.media for r in rows] == [f"media/packed-000_{i:02d}" for i in range(len(rows))]
    assert all((run_dir / f"{r.media}.png").is_file() for r in rows)
    page = (run_dir / "index.html").read_text()
    assert page.count("<tr class=") == len(rows) and "packed-000 (" in page
