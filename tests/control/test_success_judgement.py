"""The verdict of every grasp, at both sides of each of its thresholds.

:func:`grasp_succeeded` (lifted at least ``success_lift_m`` and touching both pads) and
:func:`judge_closing` (both pads touch, drag within ``drag_tolerance_m``) are checked twice:
with a small fake world implementing :class:`JudgedWorld` (exact heights, chosen pad
contacts), and with real MuJoCo grasps of a 5 cm box whose measured lift and drag set where
the threshold is put.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from simgrasp.control.execution import (
    ExecutionConfig,
    JudgedWorld,
    execute_grasp,
    grasp_succeeded,
    horizontal_drag_m,
    judge_closing,
)
from simgrasp.grasp.outcome import Failure
from simgrasp.grasp.pose import GraspPose
from simgrasp.sim.world import World

#: Heights and lifts that are exact binary fractions [m], so ``height - rest`` has no rounding.
REST_M = 0.5
LIFT_M = 0.125
#: One step below a threshold: far above rounding, far below any physical effect [m].
EPS_M = 2.0**-30


@dataclass
class FakeWorld:
    """A :class:`JudgedWorld` whose object sits at ``position_m (3,)`` [m] touching the
    (left, right) pads as ``pads`` says."""

    position_m: np.ndarray
    pads: tuple[bool, bool] = (True, True)

    def object_pose(self) -> tuple[np.ndarray, np.ndarray]:
        return np.asarray(self.position_m, dtype=np.float64), np.array([1.0, 0.0, 0.0, 0.0])

    def object_touches_pads(self) -> tuple[bool, bool]:
        return self.pads


def _at_height(height_m: float, pads: tuple[bool, bool] = (True, True)) -> JudgedWorld:
    return FakeWorld(np.array([0.3, -0.2, height_m]), pads)


# --- grasp_succeeded with a fake world ------------------------------------------------------


def test_a_lift_exactly_at_the_required_height_succeeds_and_one_step_under_fails():
    assert grasp_succeeded(_at_height(REST_M + LIFT_M), REST_M, LIFT_M)
    assert not grasp_succeeded(_at_height(REST_M + LIFT_M - EPS_M), REST_M, LIFT_M)
    assert grasp_succeeded(_at_height(REST_M + LIFT_M + EPS_M), REST_M, LIFT_M)


def test_the_lift_is_measured_from_the_rest_height_not_from_zero():
    # 0.5 m up from a rest height of 0.5 m is a lift of 0, not of 0.5 + 0.5
    assert not grasp_succeeded(_at_height(REST_M), REST_M, LIFT_M)
    assert not grasp_succeeded(_at_height(LIFT_M), REST_M, LIFT_M)  # above zero, below rest
    # a negative rest height (a table below the world origin) counts the same way
    assert grasp_succeeded(_at_height(-REST_M + LIFT_M), -REST_M, LIFT_M)
    assert not grasp_succeeded(_at_height(-REST_M + LIFT_M - EPS_M), -REST_M, LIFT_M)


@pytest.mark.parametrize(
    ("pads", "held"),
    [((True, True), True), ((True, False), False), ((False, True), False), ((False, False), False)],
)
def test_a_lifted_object_succeeds_only_touching_both_pads(pads, held):
    assert grasp_succeeded(_at_height(REST_M + 2 * LIFT_M, pads), REST_M, LIFT_M) is held


def test_both_pads_without_the_lift_is_no_success():
    assert not grasp_succeeded(_at_height(REST_M + LIFT_M - EPS_M), REST_M, LIFT_M)
    assert not grasp_succeeded(_at_height(REST_M - LIFT_M), REST_M, LIFT_M)


def test_the_default_threshold_is_ten_centimetres_above_rest():
    # What every reported success rate means (README, TrialRecord.success): >= 10 cm.
    required_m = ExecutionConfig().success_lift_m
    rest_m = 0.0
    assert grasp_succeeded(_at_height(rest_m + 0.10), rest_m, required_m)
    assert not grasp_succeeded(_at_height(rest_m + 0.10 - 1e-6), rest_m, required_m)
    assert not grasp_succeeded(_at_height(rest_m + 0.05), rest_m, required_m)


# --- judge_closing with a fake world ---------------------------------------------------------

#: Where the object stood before the gripper closed [m]; the table is at z = 0.
BEFORE_M = np.array([0.5, 0.25, 0.0])


def _moved(dx_m: float, dy_m: float, pads=(True, True), dz_m: float = 0.0) -> JudgedWorld:
    return FakeWorld(BEFORE_M + np.array([dx_m, dy_m, dz_m]), pads)


def test_a_drag_just_under_the_limit_passes_and_just_over_is_dragged():
    tolerance_m = 0.01
    # a 3-4-5 triangle: the drag is the horizontal distance, exactly 5/4 of the x component
    under = _moved(0.8 * (tolerance_m - 1e-6), 0.6 * (tolerance_m - 1e-6))
    over = _moved(0.8 * (tolerance_m + 1e-6), 0.6 * (tolerance_m + 1e-6))
    failure, drag_m = judge_closing(under, BEFORE_M, tolerance_m)
    assert failure is None and drag_m == pytest.approx(tolerance_m - 1e-6, abs=1e-15)
    failure, drag_m = judge_closing(over, BEFORE_M, tolerance_m)
    assert failure is Failure.DRAGGED and drag_m == pytest.approx(tolerance_m + 1e-6, abs=1e-15)


def test_a_drag_exactly_at_the_limit_is_tolerated():
    tolerance_m = 0.25  # exact in binary, and so is the 0.25 m move along y
    failure, drag_m = judge_closing(_moved(0.0, tolerance_m), BEFORE_M, tolerance_m)
    assert (failure, drag_m) == (None, tolerance_m)


def test_the_drag_is_horizontal_only():
    # lifted 5 cm straight up while closing: no drag; plus 6 mm across: 6 mm
    failure, drag_m = judge_closing(_moved(0.0, 0.0, dz_m=0.05), BEFORE_M, 0.01)
    assert (failure, drag_m) == (None, 0.0)
    failure, drag_m = judge_closing(_moved(-0.006, 0.0, dz_m=0.05), BEFORE_M, 0.005)
    assert failure is Failure.DRAGGED and drag_m == pytest.approx(0.006, abs=1e-15)
    assert horizontal_drag_m(np.zeros(3), np.array([3.0, -4.0, 12.0])) == 5.0


@pytest.mark.parametrize("pads", [(True, False), (False, True), (False, False)])
def test_closing_on_fewer_than_two_pads_is_an_empty_grasp_whatever_the_drag(pads):
    assert judge_closing(_moved(0.0, 0.0, pads), BEFORE_M, 0.01)[0] is Failure.EMPTY_GRASP
    assert judge_closing(_moved(0.05, 0.0, pads), BEFORE_M, 0.01)[0] is Failure.EMPTY_GRASP


def test_both_pads_and_no_drag_is_no_failure_yet():
    assert judge_closing(_moved(0.0, 0.0), BEFORE_M, 0.01) == (None, 0.0)


# --- the same rules on real simulated grasps --------------------------------------------------

pytest_sim = pytest.mark.sim


@pytest.fixture()
def held_box(box_world: World, top_down_grasp):
    """A real top-down grasp of the 5 cm box, lifted 15 cm and held: the world at the end,
    the object's rest height [m] and the execution's result."""
    box_world.reset()
    box_world.spawn_object(np.random.default_rng(0))
    rest_m = float(box_world.object_pose()[0][2])
    result = execute_grasp(box_world, top_down_grasp(box_world), box_world.table_height_m)
    assert result.success, result.detail
    return box_world, rest_m, result


@pytest_sim
def test_a_real_held_box_succeeds_at_its_measured_lift_and_fails_just_above_it(held_box):
    world, rest_m, result = held_box
    lift_m = float(world.object_pose()[0][2]) - rest_m
    assert lift_m == pytest.approx(result.lift_m, abs=1e-6)
    assert lift_m == pytest.approx(ExecutionConfig().lift_m, abs=0.02)  # about 15 cm
    assert all(world.object_touches_pads())
    assert grasp_succeeded(world, rest_m, lift_m - 1e-6)
    assert not grasp_succeeded(world, rest_m, lift_m + 1e-6)


@pytest_sim
def test_a_real_held_box_moved_onto_one_pad_is_no_success(held_box):
    world, rest_m, _ = held_box
    snapshot = world.snapshot()
    try:
        position_m, quat = world.object_pose()
        jaw_world = world.T_world_tcp()[:3, 0]
        touches = []
        for side in (1.0, -1.0):  # 3 mm towards one pad, then towards the other
            world.set_object_pose(position_m + side * 0.003 * jaw_world, quat)
            touches.append(world.object_touches_pads())
            assert float(world.object_pose()[0][2]) - rest_m > 0.10  # still high up
            assert not grasp_succeeded(world, rest_m, ExecutionConfig().success_lift_m)
        assert sorted(touches) == [(False, True), (True, False)]  # one pad each time
    finally:
        world.restore(snapshot)


@pytest_sim
def test_a_real_grasp_lifted_five_centimetres_is_not_a_success(box_world: World, top_down_grasp):
    box_world.reset()
    box_world.spawn_object(np.random.default_rng(0))
    config = ExecutionConfig(lift_m=0.05)  # held firmly, but half the required height
    result = execute_grasp(box_world, top_down_grasp(box_world), box_world.table_height_m, config)
    assert result.failure is Failure.SLIPPED, result.detail
    assert 0.03 < result.lift_m < config.success_lift_m
    assert all(box_world.object_touches_pads())  # it was held: only the height fails


def _off_centre_grasp(world: World, top_down_grasp) -> GraspPose:
    """The top-down grasp 2 cm off centre along the jaw: the near pad shoves the box."""
    world.reset()
    world.spawn_object(np.random.default_rng(4))
    grasp = top_down_grasp(world, opening_m=0.10)
    position_m = grasp.position_m + 0.02 * grasp.jaw_axis
    return GraspPose(position_m, grasp.approach, grasp.jaw_axis, grasp.opening_m)


@pytest_sim
def test_a_real_drag_just_over_the_tolerance_fails_and_just_under_it_does_not(
    box_world: World, top_down_grasp
):
    dragged = execute_grasp(
        box_world, _off_centre_grasp(box_world, top_down_grasp), box_world.table_height_m
    )
    assert dragged.failure is Failure.DRAGGED, dragged.detail
    drag_m = dragged.drag_m
    assert 0.015 < drag_m < 0.025
    # The same grasp (same seed, same physics), the tolerance put 0.1 mm above the drag:
    tolerant = ExecutionConfig(drag_tolerance_m=drag_m + 1e-4)
    result = execute_grasp(
        box_world, _off_centre_grasp(box_world, top_down_grasp), box_world.table_height_m, tolerant
    )
    assert result.drag_m == pytest.approx(drag_m, abs=1e-9)
    assert result.failure is not Failure.DRAGGED, result.detail
    # ... and 0.1 mm below it:
    strict = ExecutionConfig(drag_tolerance_m=drag_m - 1e-4)
    result = execute_grasp(
        box_world, _off_centre_grasp(box_world, top_down_grasp), box_world.table_height_m, strict
    )
    assert result.failure is Failure.DRAGGED, result.detail
