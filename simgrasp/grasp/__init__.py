"""Grasps: image rectangles and their metric, 3D grasp poses, the lifting of a rectangle to a
pose, the paper's selection rule, and why a trial failed.

- :mod:`.rectangle` — the ``(x, y, w, h, θ)`` convention, rotated IoU, the rectangle metric,
  :class:`Detections`.
- :mod:`.pose` — :class:`GraspPose`, a parallel-jaw grasp in 3D.
- :mod:`.lifting` — a rectangle and depth to a camera-frame :class:`GraspPose`.
- :mod:`.selection` — score > 0.5, then the candidate closest to the estimated centre.
- :mod:`.outcome` — :class:`Failure`, the reason a trial failed.
"""

from simgrasp.grasp.lifting import GraspPointConfig, NoDepthError, grasp_from_rectangle
from simgrasp.grasp.outcome import Failure
from simgrasp.grasp.pose import GraspPose
from simgrasp.grasp.rectangle import (
    METRIC_ANGLE_DEG,
    METRIC_JACCARD,
    Detections,
    GraspRectangle,
    angle_difference_deg,
    grasp_corners_3d,
    jaw_axis,
    rectangle_corners,
    rectangle_metric,
    rectangles_from_corners,
    rotated_iou,
    rotated_iou_pairs,
    wrap_angle_deg,
)
from simgrasp.grasp.selection import CANDIDATE_SCORE, estimate_object_centre, select_grasp

__all__ = [
    "CANDIDATE_SCORE",
    "METRIC_ANGLE_DEG",
    "METRIC_JACCARD",
    "Detections",
    "Failure",
    "GraspPointConfig",
    "GraspPose",
    "GraspRectangle",
    "NoDepthError",
    "angle_difference_deg",
    "estimate_object_centre",
    "grasp_corners_3d",
    "grasp_from_rectangle",
    "jaw_axis",
    "rectangle_corners",
    "rectangle_metric",
    "rectangles_from_corners",
    "rotated_iou",
    "rotated_iou_pairs",
    "select_grasp",
    "wrap_angle_deg",
]
