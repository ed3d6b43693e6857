"""The world: scenes compile, the arm's kinematics match the URDF, cameras, spawning."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from simgrasp.control import build_arm_world
from simgrasp.objects.materials import MATERIALS
from simgrasp.sim.robot import (
    ARM_JOINTS,
    FINGERTIP_BEYOND_TCP_M,
    GRIPPER_MAX_OPENING_M,
    HEAD_CAMERA,
    OBJECT_BODY,
    PAD_GEOMS,
    SCENES_DIR,
    SIDE_CAMERA,
    TCP_SITE,
)
from simgrasp.sim.world import WorldConfig, look_at
from tests.helpers import box_asset as write_box_asset

pytestmark = pytest.mark.sim  # every test here drives MuJoCo

# --- an independent URDF chain (Rethink's baxter_description, left arm) -----------------

#: (xyz, rpy, (lower, upper)) of joints s0 .. w2, each turning about its local z axis.
URDF_JOINTS = [
    ((0.055695, 0.0, 0.011038), (0.0, 0.0, 0.0), (-1.70168, 1.70168)),
    ((0.069, 0.0, 0.27035), (-np.pi / 2, 0.0, 0.0), (-2.147, 1.047)),
    ((0.102, 0.0, 0.0), (np.pi / 2, 0.0, np.pi / 2), (-3.05418, 3.05418)),
    ((0.069, 0.0, 0.26242), (-np.pi / 2, -np.pi / 2, 0.0), (-0.05, 2.618)),
    ((0.10359, 0.0, 0.0), (np.pi / 2, 0.0, np.pi / 2), (-3.059, 3.059)),
    ((0.01, 0.0, 0.2707), (-np.pi / 2, -np.pi / 2, 0.0), (-1.5708, 2.094)),
    ((0.115975, 0.0, 0.0), (np.pi / 2, 0.0, np.pi / 2), (-3.059, 3.059)),
]
URDF_MOUNT = ((0.024645, 0.219645, 0.118588), (0.0, 0.0, np.pi / 4))
URDF_HAND_XYZ = (0.0, 0.0, 0.11355)


def _rot_x(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _rot_y(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _urdf_origin(xyz, rpy) -> np.ndarray:
    """URDF <origin>: fixed-axis roll, pitch, yaw, R = Rz(yaw) Ry(pitch) Rx(roll)."""
    T = np.eye(4)
    T[:3, :3] = _rot_z(rpy[2]) @ _rot_y(rpy[1]) @ _rot_x(rpy[0])
    T[:3, 3] = xyz
    return T


def urdf_link_poses(q: np.ndarray) -> list[np.ndarray]:
    """World poses ``(4, 4)`` of the 7 joint frames and the hand at joint angles ``q``."""
    T = _urdf_origin(URDF_MOUNT[0], (0.0, 0.0, URDF_MOUNT[1][2]))
    poses = []
    for (xyz, rpy, _), angle in zip(URDF_JOINTS, q, strict=True):
        T_joint = np.eye(4)
        T_joint[:3, :3] = _rot_z(angle)
        T = T @ _urdf_origin(xyz, rpy) @ T_joint
        poses.append(T)
    poses.append(T @ _urdf_origin(URDF_HAND_XYZ, (0.0, 0.0, 0.0)))
    return poses


BODIES = [
    "left_upper_shoulder",
    "left_lower_shoulder",
    "left_upper_elbow",
    "left_lower_elbow",
    "left_upper_forearm",
    "left_lower_forearm",
    "left_wrist",
    "left_hand",
]


@pytest.fixture(scope="module")
def box_world(tmp_path_factory):
    return build_arm_world(write_box_asset(tmp_path_factory.mktemp("box")))


# --- scenes -----------------------------------------------------------------------------


@pytest.mark.parametrize("scene", sorted(SCENES_DIR.glob("*.xml")), ids=lambda p: p.name)
def test_every_scene_compiles(scene: Path):
    model = mujoco.MjModel.from_xml_path(str(scene))
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, nstep=10)
    assert np.all(np.isfinite(data.qpos))


def test_world_without_object_has_named_elements():
    world = build_arm_world(None)
    for camera in (HEAD_CAMERA, SIDE_CAMERA):
        world.model.camera(camera)
    world.model.site(TCP_SITE)
    for pad in PAD_GEOMS:
        world.model.geom(pad)
    assert world.table_height_m == pytest.approx(0.0)


# --- kinematics -------------------------------------------------------------------------


def test_joint_limits_match_urdf():
    world = build_arm_world(None)
    for name, (_, _, (lower, upper)) in zip(ARM_JOINTS, URDF_JOINTS, strict=True):
        np.testing.assert_allclose(world.model.joint(name).range, [lower, upper], atol=1e-9)


def test_forward_kinematics_matches_urdf_chain():
    world = build_arm_world(None)
    rng = np.random.default_rng(0)
    limits = np.array([lim for _, _, lim in URDF_JOINTS])
    worst = 0.0
    for _ in range(25):
        q = rng.uniform(limits[:, 0], limits[:, 1])
        world.data.qpos[world.arm_qpos_ids] = q
        mujoco.mj_kinematics(world.model, world.data)
        for body, T_expected in zip(BODIES, urdf_link_poses(q), strict=True):
            b = world.model.body(body).id
            worst = max(worst, float(np.abs(world.data.xpos[b] - T_expected[:3, 3]).max()))
            R = world.data.xmat[b].reshape(3, 3)
            worst = max(worst, float(np.abs(R - T_expected[:3, :3]).max()))
    assert worst < 1e-6, f"FK differs from the URDF chain by {worst:.2e}"


def test_tcp_between_the_pads_with_z_toward_the_fingertips():
    world = build_arm_world(None)
    world.set_arm_qpos(world.arm_qpos(), 0.06)
    T = world.T_world_tcp()
    left, right = (world.data.geom_xpos[world.model.geom(g).id] for g in PAD_GEOMS)
    np.testing.assert_allclose(0.5 * (left + right), T[:3, 3], atol=1e-9)
    # x = jaw axis: from the right pad to the left pad; their centres are 6 cm + 2 x 3 mm apart
    np.testing.assert_allclose((left - right) @ T[:3, 0], 0.06 + 2 * 0.003, atol=1e-9)
    hand = world.data.xpos[world.model.body("left_hand").id]
    assert (T[:3, 3] - hand) @ T[:3, 2] > 0.05  # z points away from the palm
    pad_tip_m = (left - T[:3, 3]) @ T[:3, 2] + world.model.geom("left_pad").size[2]
    assert pad_tip_m == pytest.approx(FINGERTIP_BEYOND_TCP_M)


def test_gripper_opens_to_its_maximum_and_closes():
    world = build_arm_world(None)
    world.data.ctrl[world.gripper_actuator_id] = GRIPPER_MAX_OPENING_M
    world.step(300)
    assert world.gripper_opening_m() >= 0.10
    world.data.ctrl[world.gripper_actuator_id] = -0.03
    world.step(300)
    assert world.gripper_opening_m() < 1e-3


def test_arm_holds_still_without_oscillation():
    world = build_arm_world(None)
    before = world.T_world_tcp()
    world.step(1000)
    after = world.T_world_tcp()
    assert np.linalg.norm(after[:3, 3] - before[:3, 3]) < 1e-3
    assert np.abs(world.data.qvel[world.arm_dof_ids]).max() < 1e-3


# --- cameras ----------------------------------------------------------------------------


def test_head_camera_looks_at_the_workspace_centre_60_degrees_down_without_roll():
    config = WorldConfig()
    world = build_arm_world(None, config)
    T = world.T_world_camera_true(HEAD_CAMERA)
    centre = np.array([*config.workspace_center_m, 0.0])
    forward = -T[:3, 2]  # MuJoCo cameras look along -z
    to_centre = centre - T[:3, 3]
    np.testing.assert_allclose(forward, to_centre / np.linalg.norm(to_centre), atol=1e-9)
    assert np.rad2deg(np.arcsin(-forward[2])) == pytest.approx(60.0, abs=1e-6)
    np.testing.assert_allclose(T[:2, 3], config.head_camera_xy_m, atol=1e-12)
    assert T[2, 3] == pytest.approx(np.hypot(0.45, 0.25) * np.tan(np.deg2rad(60)), abs=1e-9)
    assert abs(T[2, 0]) < 1e-9  # image x axis horizontal: no roll
    assert T[2, 1] > 0  # image up points upward
    camera = world.model.camera(HEAD_CAMERA)
    assert camera.fovy[0] == pytest.approx(20.0)
    np.testing.assert_array_equal(world.model.cam_resolution[camera.id], [320, 320])


def test_look_at_is_a_rotation():
    T = look_at(np.array([1.0, 2.0, 3.0]), np.array([0.0, 0.5, 0.0]))
    np.testing.assert_allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-12)
    assert np.linalg.det(T[:3, :3]) == pytest.approx(1.0)


# --- the object -------------------------------------------------------------------------


def test_object_body_has_the_asset_mass_and_hidden_collision_parts(box_world):
    model = box_world.model
    assert model.body(OBJECT_BODY).mass[0] == pytest.approx(0.2, rel=1e-6)
    visual = model.geom(f"{OBJECT_BODY}_visual")
    assert visual.contype[0] == 0 and visual.conaffinity[0] == 0
    part = model.geom(f"{OBJECT_BODY}_part_0")
    assert part.friction[0] == pytest.approx(MATERIALS["plastic"].nominal_friction)
    assert part.priority[0] > box_world.model.geom("left_pad").priority[0]


def test_spawn_keeps_the_footprint_inside_the_workspace(box_world):
    config = box_world.config
    half = 0.5 * config.workspace_size_m
    centre = np.asarray(config.workspace_center_m)
    rng = np.random.default_rng(0)
    for _ in range(40):
        position, quat = box_world.sample_object_pose(rng)
        yaw = 2.0 * np.arctan2(quat[3], quat[0])
        corners = np.array([[sx * 0.025, sy * 0.025] for sx in (-1, 1) for sy in (-1, 1)])
        R = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
        world_corners = position[:2] + corners @ R.T
        assert np.all(np.abs(world_corners - centre) <= half + 1e-9)


def test_spawn_settles_on_the_table_and_is_deterministic(box_world):
    box_world.reset()
    first = box_world.spawn_object(np.random.default_rng(7))
    box_world.reset()
    second = box_world.spawn_object(np.random.default_rng(7))
    np.testing.assert_array_equal(first[0], second[0])
    np.testing.assert_array_equal(first[1], second[1])
    assert first[0][2] == pytest.approx(box_world.table_height_m, abs=2e-3)
    linear, angular = box_world.object_speed()
    assert linear < box_world.config.settle_speed_m_s
    assert box_world.object_touches_pads() == (False, False)
    assert not box_world.robot_touches_table()


def test_set_object_pose_round_trips(box_world):
    box_world.reset()
    quat = np.array([np.cos(0.3), 0.0, 0.0, np.sin(0.3)])
    box_world.set_object_pose(np.array([0.6, 0.2, 0.1]), quat)
    position, got = box_world.object_pose()
    np.testing.assert_allclose(position, [0.6, 0.2, 0.1])
    np.testing.assert_allclose(got, quat)
    np.testing.assert_allclose(box_world.T_world_object()[:3, 3], [0.6, 0.2, 0.1])
