"""What a grasp policy sees and returns: one callable signature for every policy.

A policy is ``policy(view, rng) -> Detections``: given the head camera's view of the scene it
returns grasp rectangles (pixels / degrees, :mod:`simgrasp.grasp.rectangle`) with graspable scores.
The trial then applies the paper's selection rule, so the oracle, the PCA baseline and the
learned detector all go through the same downstream path.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from simgrasp.grasp.rectangle import Detections
from simgrasp.sim.camera import CameraIntrinsics


@dataclass(frozen=True)
class View:
    """The policy's input.

    Attributes:
        rgb: ``(H, W, 3)`` uint8 head-camera image.
        depth_m: ``(H, W)`` float32 z-depth [m] as the depth sensor reports it (NaN = none).
        intrinsics: the head camera's intrinsics.
        ground_truth: ``(M, 5)`` privileged ground-truth grasp rectangles of this view with
            ``ground_truth_scores (M,)``; only the oracle may read them.
        verify: privileged, only the oracle may call it: ``verify(rect (5,)) -> bool``
            executes the grasp the trial would execute for a rectangle, with the arm in the
            trial's world, and rewinds the simulation; None where no trial runs.
        chord_rects: privileged, only the oracle may call it: ``chord_rects() -> (K, 5)``
            draws rectangles across the object's true silhouette
            (:func:`~simgrasp.sim.grasp_labels.chord_rectangles`), for the oracle to verify
            where the antipodal ground truth has none that holds; drawn on call, so a
            policy that does not ask costs nothing.
    """

    rgb: np.ndarray
    depth_m: np.ndarray
    intrinsics: CameraIntrinsics
    ground_truth: np.ndarray
    ground_truth_scores: np.ndarray
    verify: Callable[[np.ndarray], bool] | None = None
    chord_rects: Callable[[], np.ndarray] = lambda: np.zeros((0, 5))


Policy = Callable[[View, np.random.Generator], Detections]
