"""Physics-verified grasp labels (as the Jacquard dataset was labelled by simulated trials).

The candidates are a view's geometric ground truth (:func:`~simgrasp.groundtruth.grasp_labels.
ground_truth_grasps`): antipodal pairs with finger clearance, seen from the camera. Up to
``max_candidates`` of them, drawn at random, are each tried by the free gripper
(:class:`~simgrasp.control.free_gripper.FreeGripperWorld`) from straight above, at the
rectangle's centre point, the jaw along its axis, opened to its width plus the trial's
``opening_margin_m``. A candidate that lifts and holds the object is a positive (Cornell's
``cpos``), any other a negative (``cneg``). Candidates not tried are not written.

In a clutter image the candidates are those of every object in the scene, and each is tried
on its own object with the others resting where they are
(:meth:`~simgrasp.control.free_gripper.FreeGripperWorld.try_grasp_in_scene`): a rectangle
across two touching objects, or one whose fingers land on a neighbour, or whose lift takes a
neighbour along, is a negative.

A relabelling can instead execute each candidate the way a benchmark trial executes a
rectangle (``simgrasp relabel --execution lifted``): the rectangle lifted from the image's
sensed depth (:func:`~simgrasp.datagen.rectangle_trials.lifted_rectangles`); ``verify_candidates``
takes that lift as ``lift``.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from simgrasp.control.free_gripper import FreeGraspConfig, FreeGripperWorld, ObjectPose
from simgrasp.grasp.lifting import GraspPointConfig
from simgrasp.grasp.outcome import Failure
from simgrasp.grasp.pose import GraspPose
from simgrasp.groundtruth.grasp_labels import ViewGrasps

#: Every verified grasp comes from straight above (the candidates are top-down grasps).
DOWN = (0.0, 0.0, -1.0)


@dataclass(frozen=True)
class VerificationConfig:
    """How many candidates are tried per view and how.

    Attributes:
        max_candidates: most candidates tried per view.
        opening_margin_m: added to the contact distance to pre-shape the gripper, as a
            trial adds it to the rectangle's width [m].
        grasp: the free gripper's motion and judgement.
    """

    max_candidates: int = 20
    opening_margin_m: float = GraspPointConfig().opening_margin_m
    grasp: FreeGraspConfig = field(default_factory=FreeGraspConfig)


@dataclass(frozen=True)
class VerifiedLabels:
    """The labels of one view.

    Attributes:
        positives: ``(P, 5)`` rectangles whose grasp held the object.
        negatives: ``(N, 5)`` rectangles whose grasp failed.
        n_candidates: geometric candidates the view had (tried or not).
        failures: failure reason -> count over the negatives.
        sim_time_s: simulated time of all trials [s].
        held: ``(P + N,)`` bool, per tried candidate in the order tried; each side keeps that
            order (``positives`` are the tried rectangles where ``held``).
    """

    positives: np.ndarray
    negatives: np.ndarray
    n_candidates: int
    failures: dict[str, int]
    sim_time_s: float
    held: np.ndarray

    @property
    def n_tried(self) -> int:
        return len(self.held)


def candidate_grasp(grasps: ViewGrasps, index: int, opening_margin_m: float) -> GraspPose:
    """The top-down grasp (world frame) that candidate ``index`` of a view stands for."""
    return GraspPose(
        grasps.top_m[index],
        np.asarray(DOWN),
        grasps.jaw_axis[index],
        float(grasps.width_m[index]) + opening_margin_m,
    )


def draw_candidates(
    n_candidates: int, max_tried: int, rng: np.random.Generator, exclude: np.ndarray | None = None
) -> np.ndarray:
    """Sorted indices of up to ``max_tried`` of a view's ``n_candidates`` candidates, drawn
    with ``rng`` without replacement, leaving out the indices in ``exclude``."""
    pool = np.setdiff1d(np.arange(n_candidates), [] if exclude is None else exclude)
    n_tried = min(len(pool), max_tried)
    return np.sort(rng.choice(pool, size=n_tried, replace=False)) if n_tried else pool[:0]


def verify_candidates(
    gripper: FreeGripperWorld,
    poses: Sequence[ObjectPose],
    grasps: ViewGrasps,
    chosen: np.ndarray,
    opening_margin_m: float,
    lift: Callable[[np.ndarray], GraspPose | Failure] | None = None,
    owners: np.ndarray | None = None,
    neighbour_lift_m: float = math.inf,
) -> VerifiedLabels:
    """Try candidates ``chosen`` of ``grasps`` on the objects at rest in ``poses`` (the
    gripper world's objects, in its order), each from the same start, and split them by
    outcome (each side in the order of ``chosen``).

    ``owners``: ``(M,)`` the object each candidate is on (None: all on the first);
    ``neighbour_lift_m``: a grasp that lifts another object this far [m] is a negative.
    ``lift``: maps a candidate's rectangle ``(5,)`` to the world-frame grasp executed, or to
    why there is none (a negative with that failure); None: the candidate's top-down grasp.
    """
    rects = grasps.rects[np.asarray(chosen, dtype=int)].reshape(-1, 5)
    held = np.zeros(len(chosen), dtype=bool)
    failures: Counter[str] = Counter()
    sim_time_s = 0.0
    for k, index in enumerate(chosen):
        if lift is None:
            grasp: GraspPose | Failure = candidate_grasp(grasps, int(index), opening_margin_m)
        else:
            grasp = lift(rects[k])
        if isinstance(grasp, Failure):
            failures[grasp.value] += 1
            continue
        target = 0 if owners is None else int(owners[index])
        result = gripper.try_grasp_in_scene(poses, target, grasp, neighbour_lift_m)
        held[k] = result.success
        sim_time_s += result.sim_time_s
        if result.failure is not None:
            failures[result.failure.value] += 1
    return VerifiedLabels(rects[held], rects[~held], len(grasps), dict(failures), sim_time_s, held)


def verify_grasps(
    gripper: FreeGripperWorld,
    poses: Sequence[ObjectPose],
    grasps: ViewGrasps,
    rng: np.random.Generator,
    config: VerificationConfig = VerificationConfig(),
    owners: np.ndarray | None = None,
    neighbour_lift_m: float = math.inf,
) -> VerifiedLabels:
    """Try up to ``config.max_candidates`` of ``grasps`` (drawn with ``rng``) on the objects
    at rest in ``poses``, each from the same start, and split them by outcome
    (:func:`verify_candidates`)."""
    chosen = draw_candidates(len(grasps), config.max_candidates, rng)
    return verify_candidates(
        gripper,
        poses,
        grasps,
        chosen,
        config.opening_margin_m,
        owners=owners,
        neighbour_lift_m=neighbour_lift_m,
    )
