"""Trials on spawned worker processes: the same rows as one process, a worker that cannot
build its policy, a worker killed mid-run then resumed, and one crashing in native code (its
stack printed). Real simulation throughout."""

from __future__ import annotations

import os
import signal
from pathlib import Path

import pytest

from simgrasp.analysis.report import read_trials
from simgrasp.bench.run_folder import FolderMode
from simgrasp.bench.runner import run_benchmark, trial_list
from simgrasp.bench.workers import NATIVE_THREAD_VARIABLES, run_in_workers
from simgrasp.errors import UserError
from simgrasp.policies import make_policy
from simgrasp.policies.pca import pca_grasp
from tests.helpers import records_without_timings

pytestmark = pytest.mark.sim


def test_two_workers_write_the_rows_of_one_process_in_its_order(two_boxes, tmp_path):
    specs = trial_list(two_boxes, 3, 0)
    for workers in (1, 2):
        run_benchmark(
            specs, "pca", make_policy("pca"), tmp_path / f"w{workers}", workers=workers,
            policy_spec="pca",
        )  # fmt: skip
    one, two = (records_without_timings(read_trials(tmp_path / f"w{n}")) for n in (1, 2))
    assert one == two and len(one) == 6


def _refuse_to_build():
    raise RuntimeError("this policy needs a GPU")


class _BuildsOnlyHere:
    """A policy that works in this process and cannot be rebuilt in another."""

    name = "fragile"

    def __call__(self, view, rng):
        return pca_grasp(view, rng)

    def __reduce__(self):
        return (_refuse_to_build, ())


def test_a_worker_that_cannot_build_its_policy_fails_the_run_in_one_line(two_boxes, tmp_path):
    specs = trial_list(two_boxes, 1, 0)
    with pytest.raises(UserError) as error:
        run_benchmark(specs, "fragile", _BuildsOnlyHere(), tmp_path / "run", workers=2)
    message = str(error.value)
    assert "a worker could not build its policy: RuntimeError: this policy needs a GPU" in message
    assert "\n" not in message


class _DiesOnce:
    """pca, but the worker running its third view kills itself with SIGKILL, once (a marker
    file says it happened)."""

    name = "dies_once"

    def __init__(self, marker: Path) -> None:
        self.marker = marker
        self.calls = 0

    def __call__(self, view, rng):
        self.calls += 1
        if self.calls == 3 and not self.marker.exists():
            self.marker.touch()
            os.kill(os.getpid(), signal.SIGKILL)
        return pca_grasp(view, rng)


def test_a_killed_worker_stops_the_run_and_resume_completes_it(two_boxes, tmp_path):
    specs = trial_list(two_boxes, 4, 0)
    run_dir = tmp_path / "run"
    policy = _DiesOnce(tmp_path / "killed")
    with pytest.raises(UserError, match="a worker process died .* continue with --resume"):
        run_benchmark(specs, "pca", policy, run_dir, workers=2)
    assert (tmp_path / "killed").exists()
    kept = read_trials(run_dir) if (run_dir / "trials.jsonl").stat().st_size else []
    assert len(kept) < len(specs)
    run_benchmark(specs, "pca", policy, run_dir, mode=FolderMode.RESUME, workers=2)
    resumed = {r.key: r for r in records_without_timings(read_trials(run_dir))}
    run_benchmark(specs, "pca", make_policy("pca"), tmp_path / "whole")
    whole = {r.key: r for r in records_without_timings(read_trials(tmp_path / "whole"))}
    assert resumed == whole


def _native_threads(policy):
    del policy
    return {name: os.environ.get(name) for name in NATIVE_THREAD_VARIABLES}


def test_workers_keep_to_one_native_thread_and_the_parent_is_unchanged(monkeypatch):
    monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    monkeypatch.setenv("OMP_NUM_THREADS", "3")  # the user's own setting is kept
    seen = list(run_in_workers([_native_threads], 1, make_policy("pca"), "pca"))
    assert seen[0]["OPENBLAS_NUM_THREADS"] == "1" and seen[0]["LP_NUM_THREADS"] == "1"
    assert seen[0]["OMP_NUM_THREADS"] == "3"
    assert "OPENBLAS_NUM_THREADS" not in os.environ and os.environ["OMP_NUM_THREADS"] == "3"


def _segfault_here(policy):
    del policy
    os.kill(os.getpid(), signal.SIGSEGV)


def test_a_worker_crashing_in_native_code_prints_where_before_the_run_stops(capfd):
    with pytest.raises(UserError, match="a worker process died"):
        list(run_in_workers([_segfault_here], 1, make_policy("pca"), "pca"))
    stderr = capfd.readouterr().err
    assert "Fatal Python error: Segmentation fault" in stderr
    assert "in _segfault_here" in stderr
