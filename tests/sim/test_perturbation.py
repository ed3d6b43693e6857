"""Perturbations applied to the compiled world: the camera moves and turns by what was drawn,
the lights change, and setting no perturbation restores the compiled scene exactly."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from simgrasp.control.arm_scene import ArmScene
from simgrasp.errors import UserError
from simgrasp.sim.perturbation import (
    LightsAndCamera,
    Perturbation,
    PerturbationConfig,
    combined_perturbations,
)
from simgrasp.sim.robot import HEAD_CAMERA
from simgrasp.sim.world import WorldConfig

pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    from tests.helpers import box_asset

    scene = ArmScene(box_asset(tmp_path_factory.mktemp("box")), WorldConfig())
    yield scene
    scene.close()


def _head_pose(scene: ArmScene) -> np.ndarray:
    mujoco.mj_forward(scene.world.model, scene.world.data)
    return scene.camera.capture(scene.world.data).T_world_camera


def test_the_camera_moves_and_turns_by_the_drawn_amount_and_comes_back(scene):
    target = LightsAndCamera(scene.world.model, HEAD_CAMERA)
    before = _head_pose(scene)
    drawn = PerturbationConfig(camera_shift_m=0.005, camera_tilt_deg=1.0).draw(
        np.random.default_rng(3)
    )
    drawn.apply(target)
    moved = _head_pose(scene)
    np.testing.assert_allclose(moved[:3, 3] - before[:3, 3], drawn.camera_shift_m, atol=1e-12)
    turn = Rotation.from_matrix(moved[:3, :3] @ before[:3, :3].T).as_rotvec()
    np.testing.assert_allclose(turn, drawn.camera_rotation_vector_rad, atol=1e-9)
    assert 0 < np.linalg.norm(turn) <= np.deg2rad(1.0)
    Perturbation().apply(target)
    np.testing.assert_allclose(_head_pose(scene), before, atol=1e-12)


def test_the_lights_scale_and_come_back(scene):
    model = scene.world.model
    target = LightsAndCamera(model, HEAD_CAMERA)
    key = model.light("key").id
    diffuse = model.light_diffuse[key].copy()
    Perturbation(light_scale=(0.5, 1.5), key_light_shift_m=(0.1, -0.2)).apply(target)
    np.testing.assert_allclose(model.light_diffuse[key], 0.5 * diffuse)
    Perturbation().apply(target)
    np.testing.assert_allclose(model.light_diffuse[key], diffuse)


def test_knobs_combine_and_an_unknown_one_lists_the_valid_ones():
    both = combined_perturbations(["camera", "lighting"])
    assert both.camera_shift_m > 0 and both.light_scale != (1.0, 1.0) and both.active
    assert not combined_perturbations([]).active
    with pytest.raises(UserError, match="valid perturbations: camera, lighting"):
        combined_perturbations(["fog"])
