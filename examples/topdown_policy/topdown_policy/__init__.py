"""An example simgrasp policy that lives outside simgrasp: a 6-DoF top-down grasp.

It finds the highest point of what stands on the table in the sensed depth (through the
robot's estimated calibration), and grasps straight down there with the jaw across the
blob's narrower horizontal side, returning :class:`simgrasp.GraspPoses` in the camera frame.

Plug it in either way:

- ``simgrasp run --policy topdown_policy:make_policy`` (this folder on ``PYTHONPATH``), or
  ``--policy topdown_policy:make_policy:0.02`` (the argument: the opening margin [m]);
- ``pip install -e examples/topdown_policy`` registers the entry point ``topdown``
  (group ``simgrasp.policies``): ``simgrasp run --policy topdown`` or ``topdown:0.02``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import simgrasp

#: Points this far above the table plane belong to the object [m].
ABOVE_TABLE_M = 0.01


@dataclass(frozen=True)
class TopDownPolicy:
    """Grasp the top of the tallest blob straight down (see the module docstring)."""

    opening_margin_m: float = 0.03
    name: str = "topdown"

    def __call__(self, view: simgrasp.View, rng: np.random.Generator) -> simgrasp.GraspPoses:
        del rng
        rows, cols = np.nonzero(np.isfinite(view.depth_m))
        pixels = np.column_stack([cols, rows]).astype(np.float64)
        camera = view.intrinsics.deproject(pixels, view.depth_m[rows, cols])
        R, t = view.T_robot_camera[:3, :3], view.T_robot_camera[:3, 3]
        robot = camera @ R.T + t
        table_z = float(np.percentile(robot[:, 2], 20))  # most of the view is table
        blob = robot[robot[:, 2] > table_z + ABOVE_TABLE_M]
        if len(blob) < 20:
            return simgrasp.GraspPoses.empty()
        top = blob[np.argmax(blob[:, 2])]
        # the blob's horizontal principal axes: close across the narrower one
        xy = blob[:, :2] - blob[:, :2].mean(axis=0)
        _, _, axes = np.linalg.svd(xy, full_matrices=False)
        minor = np.array([axes[1, 0], axes[1, 1], 0.0])
        width = float(np.ptp(xy @ axes[1]))
        centre = np.array([*blob[:, :2].mean(axis=0), top[2]])
        to_camera = R.T
        return simgrasp.GraspPoses(
            position_m=(to_camera @ (centre - t))[None],
            approach=(to_camera @ np.array([0.0, 0.0, -1.0]))[None],
            jaw_axis=(to_camera @ minor)[None],
            opening_m=np.array([width + self.opening_margin_m]),
            scores=np.ones(1),
        )


def make_policy(arg: str | None = None) -> TopDownPolicy:
    """The factory simgrasp calls: ``arg`` is the opening margin [m] (default 0.03)."""
    return TopDownPolicy() if arg is None else TopDownPolicy(opening_margin_m=float(arg))
