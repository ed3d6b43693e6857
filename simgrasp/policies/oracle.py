"""``oracle``: verified ground-truth grasps of the view, the ceiling of the closed loop.

The ground truth comes from the object's mesh in its actual pose (antipodal contact pairs,
finger clearance, reach and visibility;
:mod:`simgrasp.groundtruth.grasp_labels`), projected into the
image as rectangles. Geometry alone does not make a grasp: the oracle tries its rectangles,
in the order the paper's selection rule prefers them (closest to the centre estimated from
all of them first), each through the view's privileged ``verify``: the grasp the trial would
execute for that rectangle (lifted from the sensed depth, mapped by the estimated
calibration, the same approach, depth and squeeze) is executed by the arm in the trial's own
world, and the simulation rewound. A rectangle it returns therefore succeeds when the trial
executes it (MuJoCo is deterministic): the oracle fails only where none of the rectangles it
tries holds (``no_candidate``). Where none of them holds (or the view has
none: a shape the antipodal sampler finds no pair on), it tries the view's chord rectangles
across the object's true silhouette, in the order drawn. It returns the first rectangle that
holds (at most :data:`MAX_TRIED` of each kind are tried), or nothing when none does. Without
``verify`` (a view outside a trial) it returns the geometric ground truth as it is.
"""

from __future__ import annotations

import itertools

import numpy as np

from simgrasp.grasp.rectangle import Detections
from simgrasp.grasp.selection import centre_order
from simgrasp.policies.base import NamedPolicy, Policy, PrivilegedView
from simgrasp.policies.registry import no_argument, register_policy

#: Most ground-truth rectangles, and most chord rectangles, verified per view.
MAX_TRIED = 24


def oracle_grasps(view: PrivilegedView, rng: np.random.Generator) -> Detections:
    """The first verified ground-truth rectangle (see the module docstring)."""
    del rng
    rects, scores = view.ground_truth, view.ground_truth_scores
    if view.verify is None:
        return Detections(rects, scores)
    labelled = rects[centre_order(rects)[:MAX_TRIED]] if len(rects) else rects
    chords = (rect for rect in view.chord_rects()[:MAX_TRIED])  # drawn only if needed
    for rect in itertools.chain(labelled, chords):
        if view.verify(rect):
            return Detections(rect[None], np.ones(1))
    return Detections.empty()


@register_policy("oracle")
def make_oracle_policy(arg: str | None = None) -> Policy:
    """The oracle: privileged (it is given the view's ground truth and ``verify``)."""
    no_argument("oracle", arg)
    return NamedPolicy("oracle", oracle_grasps, privileged=True)  # type: ignore[arg-type]  # given a PrivilegedView
