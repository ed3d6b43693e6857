"""The Ray backend on a local Ray runtime with 2 CPUs: the rows of one process, in order."""

from __future__ import annotations

import tempfile
from pathlib import Path

import pytest

from simgrasp.analysis.report import read_trials
from simgrasp.bench.ray_backend import RayBackend, ShippedFile, _FileStore
from simgrasp.bench.run_folder import FolderMode
from simgrasp.bench.runner import run_benchmark, trial_list
from simgrasp.errors import UserError
from simgrasp.policies import make_policy
from simgrasp.policies.registry import DEFAULT_CHECKPOINT
from tests.bench.test_workers import _DiesOnce
from tests.helpers import records_without_timings

ray = pytest.importorskip("ray")
pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def local_ray():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


def _scratch_folders() -> set[Path]:
    return set(Path(tempfile.gettempdir()).glob("simgrasp-ray-run-*"))


def test_ray_actors_write_the_rows_of_one_process_in_its_order(local_ray, two_boxes, tmp_path):
    specs = trial_list(two_boxes, 3, 0)
    run_benchmark(specs, "pca", make_policy("pca"), tmp_path / "local")
    before = _scratch_folders()
    run_benchmark(
        specs, "pca", make_policy("pca"), tmp_path / "ray", workers=2, policy_spec="pca",
        backend=RayBackend(),
    )  # fmt: skip
    local, on_ray = (records_without_timings(read_trials(tmp_path / n)) for n in ("local", "ray"))
    assert local == on_ray and len(local) == 6
    assert _scratch_folders() <= before  # the actors' task folders are gone with their tasks


def test_a_checkpoint_is_shipped_by_content(local_ray, two_boxes, tmp_path):
    specs = trial_list(two_boxes[:1], 1, 0)
    spec = str(DEFAULT_CHECKPOINT)
    run_benchmark(specs, "default", make_policy(spec), tmp_path / "local")
    run_benchmark(
        specs, "default", make_policy(spec), tmp_path / "ray", workers=1, policy_spec=spec,
        backend=RayBackend(),
    )  # fmt: skip
    assert records_without_timings(read_trials(tmp_path / "local")) == records_without_timings(
        read_trials(tmp_path / "ray")
    )


def test_shipped_files_are_stored_once_per_content(local_ray, tmp_path):
    a, b = tmp_path / "a.obj", tmp_path / "b.obj"
    a.write_text("v 0 0 0\n")
    b.write_text("v 0 0 0\n")
    store = _FileStore()
    first, second = store.ship(a), store.ship(b)
    assert first.sha256 == second.sha256 and first.ref == second.ref
    copy = ShippedFile(first.sha256, "a.obj", first.ref).materialise(tmp_path / "node")
    assert copy.read_text() == "v 0 0 0\n" and first.sha256 in str(copy)


def test_a_ray_worker_that_cannot_build_its_policy_fails_in_one_line(
    local_ray, two_boxes, tmp_path
):
    specs = trial_list(two_boxes[:1], 1, 0)
    with pytest.raises(UserError, match="could not build its policy: ") as error:
        run_benchmark(
            specs, "p", make_policy("pca"), tmp_path / "ray", workers=1,
            policy_spec="tests.bench.test_ray_backend:refusing_factory", backend=RayBackend(),
        )  # fmt: skip
    assert "needs a GPU" in str(error.value) and "\n" not in str(error.value)


def refusing_factory(arg=None):
    """A policy factory that fails where it runs (as one needing a missing GPU would)."""
    raise RuntimeError("this policy needs a GPU")


def test_a_killed_ray_worker_stops_the_run_and_resume_completes_it(local_ray, two_boxes, tmp_path):
    specs = trial_list(two_boxes, 4, 0)
    run_dir = tmp_path / "run"
    policy = _DiesOnce(tmp_path / "killed")
    with pytest.raises(UserError, match="a Ray worker died .* continue with --resume"):
        run_benchmark(specs, "pca", policy, run_dir, workers=2, backend=RayBackend())
    assert (tmp_path / "killed").exists()
    kept = read_trials(run_dir) if (run_dir / "trials.jsonl").stat().st_size else []
    assert len(kept) < len(specs)
    run_benchmark(
        specs, "pca", policy, run_dir, mode=FolderMode.RESUME, workers=2, backend=RayBackend()
    )
    resumed = {r.key: r for r in records_without_timings(read_trials(run_dir))}
    run_benchmark(specs, "pca", make_policy("pca"), tmp_path / "whole")
    assert resumed == {r.key: r for r in records_without_timings(read_trials(tmp_path / "whole"))}
