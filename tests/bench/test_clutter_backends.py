"""Clutter scenes on every backend: one process, two worker processes and Ray actors write
the same rows, and so does a run resumed with more scenes."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from simgrasp.analysis.report import read_trials
from simgrasp.bench.clutter import SceneSpec, run_clutter_benchmark
from simgrasp.bench.protocol import get_protocol
from simgrasp.bench.ray_backend import RayBackend
from simgrasp.bench.run_folder import RUN_FILE, FolderMode
from simgrasp.bench.trial import TrialConfig
from simgrasp.errors import UserError
from simgrasp.policies import make_policy
from simgrasp.sim.clutter import ClutterConfig
from tests.helpers import box_asset, records_without_timings

pytestmark = pytest.mark.sim

SIZES = [(0.05, 0.04, 0.04), (0.045, 0.045, 0.05), (0.06, 0.04, 0.035)]
CONFIG = TrialConfig(protocol=get_protocol("clutter"), clutter=ClutterConfig("packed"))


@pytest.fixture(scope="module")
def scenes(tmp_path_factory):
    folder = tmp_path_factory.mktemp("boxes")
    boxes = []
    for i, size in enumerate(SIZES):
        (folder / f"box{i}").mkdir()
        boxes.append(replace(box_asset(folder / f"box{i}", size, 0.1), name=f"box_{i}"))
    return [SceneSpec("packed", i, 21 + i, tuple(boxes)) for i in range(2)]


def _rows(scenes, run_dir, **backend):
    run_clutter_benchmark(
        scenes, "pca", make_policy("pca"), run_dir, CONFIG, policy_spec="pca", **backend
    )
    return records_without_timings(read_trials(run_dir))


@pytest.fixture(scope="module")
def one(scenes, tmp_path_factory):
    """The rows of the two scenes run in this process."""
    rows = _rows(scenes, tmp_path_factory.mktemp("one") / "run")
    assert {r.scene["id"] for r in rows} == {"packed-000", "packed-001"}
    return rows


def test_two_workers_write_the_rows_of_one_process(scenes, one, tmp_path):
    assert _rows(scenes, tmp_path / "two", workers=2) == one


def test_resuming_with_more_scenes_extends_the_run_to_the_rows_of_the_longer_list(
    scenes, one, tmp_path
):
    run_dir = tmp_path / "run"
    first = _rows(scenes[:1], run_dir)
    assert first == [r for r in one if r.scene["id"] == "packed-000"]
    assert _rows(scenes, run_dir, mode=FolderMode.RESUME) == one
    recorded = json.loads((run_dir / RUN_FILE).read_text())["inputs"]["trials"]
    assert [key[0] for key in recorded] == ["packed-000", "packed-001"]


def test_ray_actors_write_the_rows_of_one_process(scenes, one, tmp_path):
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        on_ray = _rows(scenes, tmp_path / "ray", workers=2, backend=RayBackend())
    finally:
        ray.shutdown()
    assert on_ray == one


def test_media_on_ray_are_refused_in_one_line(scenes, tmp_path):
    with pytest.raises(UserError, match="--save-media writes media on this machine"):
        run_clutter_benchmark(
            scenes, "pca", make_policy("pca"), tmp_path / "r", CONFIG, save_media=True,
            backend=RayBackend(),
        )  # fmt: skip
