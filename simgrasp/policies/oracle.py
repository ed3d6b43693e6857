"""``oracle``: the ground-truth grasps of the view, the ceiling of the closed loop.

The ground truth comes from the object's mesh in its actual pose (antipodal contact pairs,
finger clearance, reach and visibility; :mod:`simgrasp.sim.grasp_labels`), projected into the
image as rectangles. The oracle returns them as they are, so everything after the policy
(selection, depth, calibration, IK, physics) is what it measures.
"""

from __future__ import annotations

import numpy as np

from simgrasp.grasp.rectangle import Detections
from simgrasp.policies.base import Policy, View
from simgrasp.policies.registry import register_policy


def oracle_grasps(view: View, rng: np.random.Generator) -> Detections:
    """The view's ground-truth rectangles with their scores."""
    del rng
    return Detections(view.ground_truth, view.ground_truth_scores)


@register_policy("oracle")
def make_oracle_policy() -> Policy:
    return oracle_grasps
