"""Arm control: inverse kinematics of the TCP, Cartesian motion, and grasp execution."""

from simgrasp.control.execution import (
    PHASES,
    ExecutionConfig,
    ExecutionResult,
    execute_grasp,
    grasp_succeeded,
    usable_grasp_depth_m,
)
from simgrasp.control.ik import (
    ArmIK,
    IKConfig,
    IKResult,
    T_world_clear_tcp,
    T_world_ready_tcp,
    arm_rest_poses,
    build_arm_world,
    clear_arm_qpos,
    flip_about_approach,
    pose_errors,
    ready_arm_qpos,
)
from simgrasp.control.trajectory import CartesianSegment, smoothstep

__all__ = [
    "PHASES",
    "ArmIK",
    "CartesianSegment",
    "ExecutionConfig",
    "ExecutionResult",
    "IKConfig",
    "IKResult",
    "T_world_clear_tcp",
    "T_world_ready_tcp",
    "arm_rest_poses",
    "build_arm_world",
    "clear_arm_qpos",
    "execute_grasp",
    "flip_about_approach",
    "grasp_succeeded",
    "pose_errors",
    "ready_arm_qpos",
    "smoothstep",
    "usable_grasp_depth_m",
]
