"""Why a trial ended the way it did: one enum shared by execution, judgement and reports."""

from __future__ import annotations

from enum import Enum


class Failure(str, Enum):
    """The reason a grasp trial failed; a successful trial has no failure (``None``)."""

    NO_CANDIDATE = "no_candidate"  # the policy returned no grasp rectangle
    NO_DEPTH = "no_depth"  # the chosen rectangle has no valid depth (e.g. a transparent glass)
    UNREACHABLE = "unreachable"  # IK error above tolerance for pregrasp or grasp
    COLLISION = "collision"  # arm/gripper hit the table or pushed the object before closing
    EMPTY_GRASP = "empty_grasp"  # the fingers closed on nothing
    DRAGGED = "dragged"  # closing dragged the object across the table beyond the tolerance
    SLIPPED = "slipped"  # the object was held at first, then lost during lift or hold
    LANDED_ON_TOP = "landed_on_top"  # the pads met the object from above, not beside it
    PHYSICS_ERROR = "physics_error"  # the simulation diverged or raised an error
    POLICY_ERROR = "policy_error"  # the policy raised, or returned non-finite numbers
    POLICY_TIMEOUT = "policy_timeout"  # a call outlasted --policy-timeout: its process killed
    POLICY_CRASHED = "policy_crashed"  # the policy's process exited, crashed or was killed
    NO_GRASP_POSE = "no_grasp_pose"  # the chosen rectangle gave no finite 3D grasp pose
    OBJECT_ERROR = "object_error"  # the object could not be built into a world (bad mesh)
    TRIAL_ERROR = "trial_error"  # an unexpected exception in the trial itself (a bug)
    # labelling in a clutter scene: the grasp held its target and lifted another object too
    LIFTED_NEIGHBOUR = "lifted_neighbour"
