"""A policy wrapper for one diagnostic: execute the detector's best-scored rectangle, not the
paper's centre-closest candidate.

The paper's selection rule (``simgrasp.grasp.selection``) keeps every rectangle scored above
0.5 and executes the one closest to the object centre estimated from them, so a detector's
ranking among its candidates never reaches the arm. Returning only the top-1 rectangle through
the public policy API makes the same trial execute the highest-scored grasp (or none when it
scores 0.5 or less), which tells whether that rule, rather than the detector, bounds the loop.

    PYTHONPATH=scripts/results/paper_bound simgrasp run --policy top_scored:top1:policies/default.pt
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import simgrasp
from simgrasp.policies.registry import DEFAULT_CHECKPOINT


@dataclass(frozen=True)
class TopScored:
    """``inner``'s detections cut to the best-scored one; its name is ``inner``'s + ``-top1``."""

    inner: simgrasp.Policy

    @property
    def name(self) -> str:
        return f"{self.inner.name}-top1"

    def __call__(self, view: simgrasp.View, rng: np.random.Generator) -> simgrasp.Detections:
        detections = self.inner(view, rng)
        if not isinstance(detections, simgrasp.Detections):
            kind = type(detections).__name__
            raise TypeError(f"{self.inner.name} returns {kind}, not rectangles")
        return detections[:1]


def top1(spec: str | None) -> TopScored:
    """The policy of ``spec`` (any ``--policy`` spec; None: the shipped checkpoint), top-1 only."""
    return TopScored(simgrasp.make_policy(spec or str(DEFAULT_CHECKPOINT)))
