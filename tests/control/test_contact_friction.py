"""Contact friction by material, in the real simulation: the object's coefficient is the one
MuJoCo uses at the pads, a slippery object slips where a grippy one holds, and every material
holds below and slips above the Coulomb limit of the squeeze it is given."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from simgrasp.control.free_gripper import FreeGripperWorld
from simgrasp.grasp.outcome import Failure
from simgrasp.grasp.pose import GraspPose
from simgrasp.objects.materials import MATERIALS
from simgrasp.sim.robot import GRIPPER_ACTUATOR, PAD_GEOMS
from simgrasp.sim.world import object_collision_geoms, set_object_friction
from tests.helpers import box_asset

pytestmark = pytest.mark.sim

GRAVITY_M_S2 = 9.81
BOX_M = (0.05, 0.05, 0.05)
REST = np.array([0.6, 0.25, 0.0])
UPRIGHT = np.array([1.0, 0.0, 0.0, 0.0])
#: Straight down onto the box's top centre, the jaw across two faces.
GRASP = GraspPose([0.6, 0.25, 0.05], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0], 0.07)


def _gripper(tmp_path, mass_kg: float) -> FreeGripperWorld:
    return FreeGripperWorld(box_asset(tmp_path, BOX_M, mass_kg))


def _pad_contacts(gripper: FreeGripperWorld) -> list[int]:
    pads = {gripper.model.geom(g).id for g in PAD_GEOMS}
    parts = set(object_collision_geoms(gripper.model).tolist())
    return [
        i
        for i in range(gripper.data.ncon)
        if {int(gripper.data.contact[i].geom[0]), int(gripper.data.contact[i].geom[1])} & pads
        and {int(gripper.data.contact[i].geom[0]), int(gripper.data.contact[i].geom[1])} & parts
    ]


def _squeeze_n(gripper: FreeGripperWorld) -> float:
    """Mean normal force [N] one pad presses on the held object (MuJoCo's contact forces)."""
    force = np.zeros(6)
    total = 0.0
    for i in _pad_contacts(gripper):
        mujoco.mj_contactForce(gripper.model, gripper.data, i, force)
        total += force[0]
    return total / 2.0


def test_the_pads_grip_with_the_objects_friction_not_the_larger_one(tmp_path):
    gripper = _gripper(tmp_path, 0.2)
    set_object_friction(gripper.model, 0.3)
    assert gripper.try_grasp(REST, UPRIGHT, GRASP).success
    contacts = _pad_contacts(gripper)
    assert contacts, "the held box touches the pads"
    # MuJoCo's own per-contact friction: the object's 0.3, though the pads have 1.5
    assert {round(float(gripper.data.contact[i].friction[0]), 9) for i in contacts} == {0.3}


def test_a_slippery_object_slips_where_a_grippy_one_holds_under_the_same_grasp(tmp_path):
    gripper = _gripper(tmp_path, 3.0)
    set_object_friction(gripper.model, 0.3)
    slippery = gripper.try_grasp(REST, UPRIGHT, GRASP)
    set_object_friction(gripper.model, 1.0)
    grippy = gripper.try_grasp(REST, UPRIGHT, GRASP)
    assert slippery.failure is Failure.SLIPPED and slippery.lift_m < 0.05
    assert grippy.success and grippy.lift_m > 0.09


@pytest.fixture(scope="module")
def squeeze_n(tmp_path_factory) -> float:
    """The pads' squeeze on a light held box, measured once (it does not depend on mass)."""
    gripper = _gripper(tmp_path_factory.mktemp("light"), 0.1)
    set_object_friction(gripper.model, 1.0)
    assert gripper.try_grasp(REST, UPRIGHT, GRASP).success
    return _squeeze_n(gripper)


def test_each_pad_squeezes_with_the_gripper_actuators_force_limit(tmp_path, squeeze_n):
    model = _gripper(tmp_path, 0.1).model
    force_limit_n = float(abs(model.actuator(GRIPPER_ACTUATOR).forcerange[0]))
    assert squeeze_n == pytest.approx(force_limit_n, rel=0.01)  # the README's 45 N


@pytest.mark.parametrize("material", list(MATERIALS))
def test_each_material_holds_below_and_slips_above_its_coulomb_limit(tmp_path, squeeze_n, material):
    mu = MATERIALS[material].nominal_friction
    # two pads, each pressing with the squeeze: friction carries at most 2 mu N
    critical_kg = 2.0 * mu * squeeze_n / GRAVITY_M_S2
    outcomes = {}
    # MuJoCo's soft friction creeps under a load near the limit: over the benchmark's 1 s
    # hold a 5.8 kg rubber box (0.6 of its limit) creeps 7 mm, off the pads; at half it holds.
    for factor in (0.5, 1.6):
        gripper = _gripper(tmp_path, factor * critical_kg)  # compiled: the file may change
        set_object_friction(gripper.model, mu)
        outcomes[factor] = gripper.try_grasp(REST, UPRIGHT, GRASP)
    assert outcomes[0.5].success, (material, critical_kg)
    assert outcomes[1.6].failure is Failure.SLIPPED, (material, critical_kg)
