"""Straight-line Cartesian motion of the TCP: interpolation between two poses."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation


@dataclass(frozen=True)
class CartesianSegment:
    """A straight line in position with a constant-axis rotation (slerp) in orientation.

    ``pose(0)`` is ``T_world_start``, ``pose(1)`` is ``T_world_end``; ``s`` in between
    moves the position linearly and the orientation by the fraction ``s`` of the one
    rotation that takes the start orientation to the end orientation.
    """

    T_world_start: np.ndarray
    T_world_end: np.ndarray

    def __post_init__(self) -> None:
        # Derived attributes, declared here rather than in the class body so that they are
        # not dataclass fields (constructor arguments, repr, equality).
        self._start_rotation: Rotation
        self._rotvec_start_end: np.ndarray
        start = Rotation.from_matrix(self.T_world_start[:3, :3])
        end = Rotation.from_matrix(self.T_world_end[:3, :3])
        object.__setattr__(self, "_start_rotation", start)
        object.__setattr__(self, "_rotvec_start_end", (start.inv() * end).as_rotvec())

    @property
    def length_m(self) -> float:
        """Distance the TCP travels [m]."""
        return float(np.linalg.norm(self.T_world_end[:3, 3] - self.T_world_start[:3, 3]))

    @property
    def angle_rad(self) -> float:
        """Angle the TCP turns through [rad]."""
        return float(np.linalg.norm(self._rotvec_start_end))

    def duration_s(self, speed_m_s: float, angular_speed_rad_s: float) -> float:
        """Time to run the segment at the given linear [m/s] and angular [rad/s] speeds."""
        return max(self.length_m / speed_m_s, self.angle_rad / angular_speed_rad_s)

    def pose(self, s: float) -> np.ndarray:
        """``(4, 4)`` pose at the fraction ``s`` in [0, 1] (clipped) of the segment."""
        s = float(np.clip(s, 0.0, 1.0))
        T = np.eye(4)
        T[:3, 3] = (1.0 - s) * self.T_world_start[:3, 3] + s * self.T_world_end[:3, 3]
        rotation = self._start_rotation * Rotation.from_rotvec(s * self._rotvec_start_end)
        T[:3, :3] = rotation.as_matrix()
        return T


def smoothstep(s: float) -> float:
    """Cubic ease-in/ease-out of ``s`` in [0, 1]: zero velocity at both ends."""
    s = float(np.clip(s, 0.0, 1.0))
    return s * s * (3.0 - 2.0 * s)
