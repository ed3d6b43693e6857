"""The robot and scene's names, paths and fixed numbers: a leaf that world, IK, calibration
and the free gripper import, and that imports nothing of simgrasp but where its files are.

Like mujoco_playground's ``aloha_constants.py``: every MJCF name the code looks up is here,
once, beside the files that define it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simgrasp.resources import shipped_dir

SCENES_DIR = shipped_dir("scenes")
ARM_XML = SCENES_DIR / "baxter_left_arm.xml"
TABLE_XML = SCENES_DIR / "table_workspace.xml"

#: Arm joints from shoulder to wrist, in qpos order.
ARM_JOINTS = ("left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1", "left_w2")
#: The arm's position actuators carry the names of their joints.
ARM_ACTUATORS = ARM_JOINTS
FINGER_JOINTS = ("left_finger_slide", "right_finger_slide")
#: Position actuator whose control is the target opening between the pads [m]; a negative
#: target squeezes with the actuator's full force limit.
GRIPPER_ACTUATOR = "gripper"
#: Site at the centre between the finger pads: z = approach direction, x = jaw axis.
TCP_SITE = "tcp"
PAD_GEOMS = ("left_pad", "right_pad")
#: Largest opening between the pad faces [m] (each finger slides 0 .. 0.055 m).
GRIPPER_MAX_OPENING_M = 0.11
#: How far the fingertips reach beyond the TCP along the approach [m].
FINGERTIP_BEYOND_TCP_M = 0.02
#: The first body of the robot: every body in its subtree is "the robot".
ROBOT_ROOT_BODY = "torso"
OBJECT_BODY = "object"
TABLE_GEOMS = ("table_top", "floor")
HEAD_CAMERA = "head_camera"
SIDE_CAMERA = "side_camera"

#: Object geom groups: the renderer shows groups 0-2 by default, so collision parts are hidden.
VISUAL_GROUP = 2
COLLISION_GROUP = 3


@dataclass(frozen=True)
class ArmRestPoses:
    """The arm's two rest configurations, ``(7,)`` joint angles [rad] in :data:`ARM_JOINTS`
    order: ``ready`` (TCP above the workspace centre, pointing down) and ``clear`` (out of the
    head camera's view). The IK layer solves them (:func:`simgrasp.control.arm_rest_poses`);
    the world only holds them."""

    ready_qpos: np.ndarray
    clear_qpos: np.ndarray
