"""Protocols: the named ways a benchmark trial can be run, recorded in every row and run.json.

A protocol fixes what the robot senses and how it chooses; the physics (contact friction by
material, the drag rule) is the same in every protocol.

- ``paper`` (the default): as the paper's Baxter experiment ran. Kinect-like depth; the
  markers of the 4-point calibration seen through that sensor (noisy image and depth); the
  table height the fingertips keep clear of estimated from depth (RANSAC plane); the paper's
  selection rule only: candidates are rectangles scored above 0.5, and with none the trial
  ends as ``no_candidate``.
- ``ideal``: this project's earlier setting, for continuity: exact depth, exactly rendered
  markers, the simulator's table height, and the top-1 rectangle executed when no score
  passes 0.5.
- ``clutter``: ``paper``'s sensing and selection on VGN-style scenes of 3 to 6 objects
  (``pile`` or ``packed``, :mod:`simgrasp.sim.clutter`), grasped until the table is clear or
  two attempts in a row fail (:mod:`simgrasp.bench.clutter`); a run's ``--trials`` is its
  number of scenes.
"""

from __future__ import annotations

from dataclasses import dataclass

from simgrasp.registry import Registry


@dataclass(frozen=True)
class Protocol:
    """A named sensing and selection setting.

    Attributes:
        name: e.g. ``"paper"``.
        depth_sensor: the depth model of trials and of the calibration image.
        sensed_calibration: the calibration markers are seen through ``depth_sensor`` and a
            noisy colour image (False: rendered exactly).
        table_from_depth: the fingertip clearance is kept above the table plane estimated
            from the trial's depth (False: the simulator's table height).
        top1_fallback: with no rectangle scored above 0.5, execute the best-scored one
            (False: the trial ends as ``no_candidate``, as in the paper).
        clutter: trials are clutter scenes, one row per grasp attempt (False: one object,
            one row per trial).
    """

    name: str
    depth_sensor: str
    sensed_calibration: bool
    table_from_depth: bool
    top1_fallback: bool
    clutter: bool = False


PROTOCOLS: Registry[Protocol] = Registry("protocol")
PROTOCOLS.register(
    "paper",
    Protocol(
        "paper",
        depth_sensor="kinect",
        sensed_calibration=True,
        table_from_depth=True,
        top1_fallback=False,
    ),
)
PROTOCOLS.register(
    "ideal",
    Protocol(
        "ideal",
        depth_sensor="ideal",
        sensed_calibration=False,
        table_from_depth=False,
        top1_fallback=True,
    ),
)
PROTOCOLS.register(
    "clutter",
    Protocol(
        "clutter",
        depth_sensor="kinect",
        sensed_calibration=True,
        table_from_depth=True,
        top1_fallback=False,
        clutter=True,
    ),
)

#: The protocol of a run that names none.
DEFAULT_PROTOCOL = "paper"


def get_protocol(name: str) -> Protocol:
    """The protocol called ``name``; a UserError lists the valid ones otherwise."""
    return PROTOCOLS.lookup(name)
