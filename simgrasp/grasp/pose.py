"""A parallel-jaw grasp in 3D: where the gripper's TCP goes and how it is turned.

All vectors are in one frame, named by the caller (the robot's world frame in a trial,
the camera frame before calibration maps it). Units: metres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class GraspPose:
    """A parallel-jaw grasp.

    Attributes:
        position_m: ``(3,)`` the grasp point: the visible surface point the fingers close
            around (the minimum-depth point of the chosen rectangle).
        approach: ``(3,)`` unit vector the gripper travels along to reach the grasp point,
            pointing *into* the object (the negated mean surface normal).
        jaw_axis: ``(3,)`` unit vector the fingers open and close along, orthogonal to
            ``approach``. ``jaw_axis`` and ``-jaw_axis`` describe the same grasp.
        opening_m: jaw opening to pre-shape before the approach [m].
    """

    position_m: np.ndarray
    approach: np.ndarray
    jaw_axis: np.ndarray
    opening_m: float

    def __post_init__(self) -> None:
        approach = _unit(self.approach)
        jaw = np.asarray(self.jaw_axis, dtype=np.float64)
        jaw = _unit(jaw - approach * float(jaw @ approach))
        object.__setattr__(self, "position_m", np.array(self.position_m, dtype=np.float64))
        object.__setattr__(self, "approach", approach)
        object.__setattr__(self, "jaw_axis", jaw)
        object.__setattr__(self, "opening_m", float(self.opening_m))

    def is_finite(self) -> bool:
        """Whether every number of the pose is finite (a degenerate normal or depth gives NaN)."""
        values = np.concatenate([self.position_m, self.approach, self.jaw_axis, [self.opening_m]])
        return bool(np.all(np.isfinite(values)))

    def rotation(self) -> np.ndarray:
        """``(3, 3)`` rotation whose columns are the TCP axes: x = jaw axis, z = approach."""
        x, z = self.jaw_axis, self.approach
        return np.column_stack([x, np.cross(z, x), z])

    def flipped(self) -> GraspPose:
        """The same grasp with the jaw axis reversed (the TCP yawed by 180 degrees)."""
        return GraspPose(self.position_m, self.approach, -self.jaw_axis, self.opening_m)

    def with_level_jaw(self, down: np.ndarray) -> GraspPose:
        """This grasp with its jaw axis made horizontal (orthogonal to ``down``) and the
        approach turned into the plane orthogonal to that jaw axis.

        Both fingertips then reach the same height, so a tilted approach does not dip one
        finger toward the table; the approach keeps its tilt along the finger plates.
        """
        down = _unit(down)
        jaw = self.jaw_axis - down * float(self.jaw_axis @ down)
        if np.linalg.norm(jaw) < 1e-9:  # jaw along the vertical: nothing sensible to level
            return self
        jaw = _unit(jaw)
        approach = self.approach - jaw * float(self.approach @ jaw)
        if np.linalg.norm(approach) < 1e-9:
            approach = down
        return GraspPose(self.position_m, approach, jaw, self.opening_m)

    def with_tilt_limit(self, down: np.ndarray, max_tilt_rad: float) -> GraspPose:
        """This grasp with its approach turned toward ``down`` until it is at most
        ``max_tilt_rad`` from it (unchanged if already within); the jaw axis follows."""
        down = _unit(down)
        tilt = float(np.arccos(np.clip(self.approach @ down, -1.0, 1.0)))
        if tilt <= max_tilt_rad:
            return self
        axis = np.cross(self.approach, down)
        if np.linalg.norm(axis) < 1e-9:  # pointing straight up: turn about the jaw axis
            axis = self.jaw_axis
        axis = _unit(axis)
        angle = tilt - max_tilt_rad
        return GraspPose(
            self.position_m,
            _rotate(self.approach, axis, angle),
            _rotate(self.jaw_axis, axis, angle),
            self.opening_m,
        )

    def transformed(self, T_to_from: np.ndarray) -> GraspPose:
        """This grasp expressed in another frame, given the ``(4, 4)`` transform to it."""
        R, t = T_to_from[:3, :3], T_to_from[:3, 3]
        return GraspPose(
            R @ self.position_m + t, R @ self.approach, R @ self.jaw_axis, self.opening_m
        )

    def as_dict(self) -> dict[str, object]:
        return {
            "position_m": [round(float(v), 6) for v in self.position_m],
            "approach": [round(float(v), 6) for v in self.approach],
            "jaw_axis": [round(float(v), 6) for v in self.jaw_axis],
            "opening_m": round(self.opening_m, 6),
        }


@dataclass(frozen=True)
class GraspPoses:
    """6-DoF grasps a policy returns instead of image rectangles, in the head camera's
    *optical* frame (x right, y down, z forward; the frame of the view's intrinsics and of
    ``View.T_robot_camera``).

    Row ``i`` of every array is one grasp, as :class:`GraspPose` describes it: the point the
    fingers close around, the approach into the object, the jaw axis and the opening; and its
    graspable score in ``[0, 1]`` (the paper's selection keeps those above 0.5).

    Attributes:
        position_m: ``(N, 3)`` [m]; approach, jaw_axis: ``(N, 3)`` unit vectors;
        opening_m: ``(N,)`` [m]; scores: ``(N,)``.
    """

    position_m: np.ndarray
    approach: np.ndarray
    jaw_axis: np.ndarray
    opening_m: np.ndarray
    scores: np.ndarray

    def __post_init__(self) -> None:
        for name in ("position_m", "approach", "jaw_axis"):
            value = np.asarray(getattr(self, name), dtype=np.float64).reshape(-1, 3)
            object.__setattr__(self, name, value)
        for name in ("opening_m", "scores"):
            object.__setattr__(self, name, np.asarray(getattr(self, name), np.float64).ravel())
        n = len(self.position_m)
        if not all(
            len(getattr(self, f)) == n for f in ("approach", "jaw_axis", "opening_m", "scores")
        ):
            raise ValueError("GraspPoses: every array needs one row per grasp")

    @classmethod
    def empty(cls) -> GraspPoses:
        return cls(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0), np.zeros(0))

    def __len__(self) -> int:
        return len(self.scores)

    def is_finite(self) -> bool:
        """Whether every number is finite."""
        arrays = (self.position_m, self.approach, self.jaw_axis, self.opening_m, self.scores)
        return all(bool(np.all(np.isfinite(a))) for a in arrays)

    def pose(self, index: int) -> GraspPose:
        """Grasp ``index`` as a :class:`GraspPose` (optical camera frame)."""
        return GraspPose(
            self.position_m[index],
            self.approach[index],
            self.jaw_axis[index],
            float(self.opening_m[index]),
        )


def _rotate(vector: np.ndarray, axis: np.ndarray, angle_rad: float) -> np.ndarray:
    """``vector`` rotated by ``angle_rad`` about the unit ``axis`` (Rodrigues)."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return vector * c + np.cross(axis, vector) * s + axis * float(axis @ vector) * (1 - c)


def _unit(vector: np.ndarray) -> np.ndarray:
    vector = np.asarray(vector, dtype=np.float64).reshape(3)
    norm = float(np.linalg.norm(vector))
    if norm < 1e-12:
        raise ValueError("a grasp direction must be a non-zero vector")
    return vector / norm
