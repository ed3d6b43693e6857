"""The clutter scene's ending rule, simulated for real: two failed attempts *in a row* end a
scene, and a success in between starts the count again.

A scripted policy fails on purpose (it returns nothing: ``no_candidate``) on the attempts it
is told to, and on the others is the oracle, whose verified grasps hold when executed (the
simulator is deterministic). Nothing of the scene, the trial or the simulator is replaced.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from simgrasp.bench.clutter import SceneSpec, run_scene
from simgrasp.bench.protocol import get_protocol
from simgrasp.bench.runner import protocol_calibration
from simgrasp.bench.trial import TrialConfig
from simgrasp.grasp.rectangle import Detections
from simgrasp.policies.base import NamedPolicy, PrivilegedView
from simgrasp.policies.oracle import oracle_grasps
from simgrasp.sim.clutter import ClutterConfig
from tests.helpers import box_asset

pytestmark = pytest.mark.sim

SIZES_M = [(0.05, 0.04, 0.04), (0.045, 0.045, 0.05), (0.06, 0.04, 0.035)]


@pytest.fixture()
def three_boxes(tmp_path):
    boxes = []
    for i, size in enumerate(SIZES_M):
        (tmp_path / f"box{i}").mkdir()
        boxes.append(replace(box_asset(tmp_path / f"box{i}", size, 0.1), name=f"box_{i}"))
    return boxes


def _scripted(fail_on: set[int]) -> NamedPolicy:
    """The oracle, except on the attempts (counted from 0) in ``fail_on``: nothing."""
    calls = [0]

    def policy(view: PrivilegedView, rng: np.random.Generator) -> Detections:
        attempt = calls[0]
        calls[0] += 1
        return Detections.empty() if attempt in fail_on else oracle_grasps(view, rng)

    return NamedPolicy("scripted", policy, privileged=True)


def _run(boxes, fail_on: set[int], max_failures: int = 2):
    clutter = ClutterConfig("packed", max_consecutive_failures=max_failures)
    config = TrialConfig(protocol=get_protocol("clutter"), clutter=clutter)
    spec = SceneSpec("packed", 0, 7, tuple(boxes))
    return run_scene(spec, "scripted", _scripted(fail_on), protocol_calibration(config, 0), config)


def test_a_success_between_two_failures_starts_the_count_again(three_boxes):
    # fail, succeed, fail, fail: the scene ends at the 4th attempt, not the 3rd
    rows = _run(three_boxes, fail_on={0, 2, 3}).rows
    assert [r.success for r in rows] == [False, True, False, False]
    assert [r.failure.value if r.failure else None for r in rows] == [
        "no_candidate",
        None,
        "no_candidate",
        "no_candidate",
    ]
    assert [r.scene["ended"] for r in rows] == [None, None, None, "failures"]
    assert rows[1].scene["removed"] == rows[1].object
    assert [len(r.scene["on_table"]) for r in rows] == [3, 3, 2, 2]


def test_one_failure_in_a_row_does_not_end_a_scene_and_the_limit_is_configurable(three_boxes):
    # with a limit of 1, the first failure ends it; with 3, three in a row are needed
    rows = _run(three_boxes, fail_on={0, 1, 2, 3}, max_failures=1).rows
    assert len(rows) == 1 and rows[0].scene["ended"] == "failures"
    rows = _run(three_boxes, fail_on={0, 1, 2, 3}, max_failures=3).rows
    assert len(rows) == 3 and [r.scene["ended"] for r in rows] == [None, None, "failures"]
