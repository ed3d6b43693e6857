"""What a grasp policy sees and returns: one calling convention for every policy.

A policy is any object with a ``name`` and ``policy(view, rng)`` returning either
:class:`~simgrasp.grasp.rectangle.Detections` (image rectangles with graspable scores) or
:class:`~simgrasp.grasp.pose.GraspPoses` (6-DoF grasps in the camera frame). The trial then
applies the paper's selection rule to either (a grasp pose through its image rectangle,
:func:`~simgrasp.grasp.lifting.pose_rectangles`) and executes the chosen grasp through the
same calibration, IK and judgement, so every policy goes down the same path.

A :class:`View` holds what a robot has: the head camera's RGB, the depth sensor's depth, the
intrinsics and the robot's *estimated* calibration. Ground truth is not in it. A policy that
declares ``privileged = True`` (the oracle) is given a :class:`PrivilegedView` instead, and
its rows and tables say so.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from simgrasp.camera_model import CameraIntrinsics
from simgrasp.grasp.pose import GraspPoses
from simgrasp.grasp.rectangle import Detections

#: What a policy returns.
PolicyOutput = Detections | GraspPoses


@dataclass(frozen=True)
class View:
    """The policy's input: what the robot senses.

    Attributes:
        rgb: ``(H, W, 3)`` uint8 head-camera image.
        depth_m: ``(H, W)`` float32 z-depth [m] as the depth sensor reports it (NaN = none).
        intrinsics: the head camera's intrinsics (pixels of the optical frame).
        T_robot_camera: ``(4, 4)`` the robot's *estimated* calibration: optical camera frame
            -> robot frame (x forward, y left, z up) [m]; what a 6-DoF policy plans with.
    """

    rgb: np.ndarray
    depth_m: np.ndarray
    intrinsics: CameraIntrinsics
    T_robot_camera: np.ndarray = field(default_factory=lambda: np.eye(4))


@dataclass(frozen=True)
class PrivilegedView(View):
    """A :class:`View` with the simulator's privileged knowledge, given only to policies that
    declare ``privileged = True``.

    Attributes:
        ground_truth: ``(M, 5)`` ground-truth grasp rectangles of this view with
            ``ground_truth_scores (M,)``.
        verify: ``verify(rect (5,)) -> bool`` executes the grasp the trial would execute for
            a rectangle, with the arm in the trial's world, and rewinds the simulation; None
            where no trial runs.
        chord_rects: ``chord_rects() -> (K, 5)`` draws rectangles across the objects' true
            silhouette (:func:`~simgrasp.groundtruth.grasp_labels.chord_rectangles`); drawn on call.
    """

    ground_truth: np.ndarray = field(default_factory=lambda: np.zeros((0, 5)))
    ground_truth_scores: np.ndarray = field(default_factory=lambda: np.zeros(0))
    verify: Callable[[np.ndarray], bool] | None = None
    chord_rects: Callable[[], np.ndarray] = lambda: np.zeros((0, 5))


@runtime_checkable
class Policy(Protocol):
    """A grasp policy: its ``name`` (the label of its rows) and one call per view.

    A policy may also set ``privileged = True`` to be given a :class:`PrivilegedView`.
    """

    @property
    def name(self) -> str: ...

    def __call__(self, view: View, rng: np.random.Generator) -> Detections | GraspPoses: ...


@dataclass(frozen=True)
class NamedPolicy:
    """A plain function ``fn(view, rng)`` as a :class:`Policy` called ``name``."""

    name: str
    fn: Callable[[View, np.random.Generator], Detections | GraspPoses]
    privileged: bool = False

    def __call__(self, view: View, rng: np.random.Generator) -> Detections | GraspPoses:
        return self.fn(view, rng)


def is_privileged(policy: object) -> bool:
    """Whether ``policy`` declares ``privileged = True`` (it reads ground truth)."""
    return bool(getattr(policy, "privileged", False))
