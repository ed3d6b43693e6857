"""Arm control: inverse kinematics of the TCP and the execution of a grasp."""

from simgrasp.control.ik import ArmIK, IKConfig, IKResult, ready_arm_qpos

__all__ = ["ArmIK", "IKConfig", "IKResult", "ready_arm_qpos"]
