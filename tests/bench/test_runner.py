"""Many trials in the real simulator: determinism, independence of trials, recomputable reports."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from simgrasp.analysis.report import SUMMARY_FILE, read_trials, summarize
from simgrasp.bench.runner import run_benchmark, trial_list
from simgrasp.grasp.outcome import Failure
from simgrasp.grasp.rectangle import Detections
from simgrasp.policies import make_policy
from simgrasp.sim.calibration import run_calibration

pytestmark = pytest.mark.sim  # every test here drives MuJoCo


@pytest.fixture(scope="module")
def calibration():
    return run_calibration()


def _without_timings(records) -> list[dict]:
    return [{k: v for k, v in r.to_json().items() if k != "timings"} for r in records]


def test_oracle_run_is_deterministic_and_recomputable(box, tmp_path, calibration):
    specs = trial_list([box], trials=3, run_seed=0)
    policy = make_policy("oracle")
    first = run_benchmark(specs, "oracle", policy, tmp_path / "a", calibration=calibration)
    run_benchmark(specs, "oracle", policy, tmp_path / "b", calibration=calibration)
    rows_a, rows_b = read_trials(tmp_path / "a"), read_trials(tmp_path / "b")
    assert _without_timings(rows_a) == _without_timings(rows_b)

    # The summary on disk is a function of the rows alone.
    written = json.loads((tmp_path / "a" / SUMMARY_FILE).read_text())
    assert written == json.loads(json.dumps(summarize(rows_a)))
    assert written == json.loads(json.dumps(first))

    # The oracle grasps a box: lifted at least 10 cm whenever it counts as a success.
    assert sum(row.success for row in rows_a) >= 2
    for row in rows_a:
        if row.success:
            assert row.execution is not None and row.execution["lift_m"] >= 0.10
            assert row.detection_ok is True


def test_trial_does_not_depend_on_the_trials_before_it(box, tmp_path, calibration):
    policy = make_policy("oracle")
    specs = trial_list([box], trials=3, run_seed=7)
    run_benchmark(specs, "oracle", policy, tmp_path / "all", calibration=calibration)
    run_benchmark(specs[2:], "oracle", policy, tmp_path / "last", calibration=calibration)
    last_of_all = _without_timings(read_trials(tmp_path / "all"))[2]
    alone = _without_timings(read_trials(tmp_path / "last"))[0]
    assert last_of_all == alone


def test_an_object_that_cannot_be_built_gets_object_error_rows_and_the_run_goes_on(
    box, tmp_path, calibration
):
    # A one-triangle mesh: nothing can make a convex hull or a body of it.
    triangle = tmp_path / "triangle.obj"
    triangle.write_text("v 0 0 0\nv 0.03 0 0\nv 0 0.03 0\nf 1 2 3\n")
    broken = replace(box, name="triangle", visual_mesh=triangle, collision_meshes=(triangle,))
    specs = trial_list([broken, box], trials=2, run_seed=0)
    summary = run_benchmark(
        specs, "oracle", make_policy("oracle"), tmp_path / "run", calibration=calibration
    )
    rows = read_trials(tmp_path / "run")
    assert [(r.object, r.failure) for r in rows[:2]] == [("triangle", Failure.OBJECT_ERROR)] * 2
    assert all(r.error for r in rows[:2])
    assert [r.object for r in rows[2:]] == ["test_box", "test_box"]
    assert summary["overall"]["trials"] == 4 and summary["overall"]["successes"] >= 1
    assert "triangle #0" in (tmp_path / "run" / "errors.log").read_text()


def _raising_policy(view, rng):
    raise RuntimeError("the network is not loaded")


def _nan_width_policy(view, rng):
    # A rectangle at the image centre whose jaw opening is NaN: the policy's fault.
    return Detections(np.array([[160.0, 160.0, np.nan, 20.0, 0.0]]), np.ones(1))


@pytest.mark.parametrize(
    ("policy", "failure", "error"),
    [
        (_raising_policy, "policy_error", "RuntimeError: the network is not loaded"),
        (
            _nan_width_policy,
            "policy_error",
            "the policy returned a rectangle or score that is not finite",
        ),
    ],
)
def test_a_policy_that_raises_or_returns_nan_is_a_policy_error_and_the_run_goes_on(
    box, tmp_path, calibration, policy, failure, error
):
    specs = trial_list([box], trials=2, run_seed=0)
    run_benchmark(specs, "custom", policy, tmp_path / "run", calibration=calibration)
    rows = read_trials(tmp_path / "run")
    assert [r.failure for r in rows] == [Failure(failure)] * 2
    assert [r.error for r in rows] == [error, error]
