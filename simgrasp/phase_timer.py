"""Wall-clock time per named phase of one piece of work (a trial, a grasp execution, a
dataset image): one stopwatch instead of a closure in every loop."""

from __future__ import annotations

import time


class PhaseTimer:
    """Seconds per phase, each lap measured from the previous lap (or the start).

    A phase lapped twice accumulates. Timings are measurements of the machine, never inputs
    of a result: rows compare equal without them.
    """

    def __init__(self) -> None:
        self._clock = time.perf_counter()
        self.seconds: dict[str, float] = {}

    def lap(self, phase: str) -> float:
        """End ``phase`` now; returns the seconds it took this time [s]."""
        now = time.perf_counter()
        elapsed = now - self._clock
        self.seconds[phase] = self.seconds.get(phase, 0.0) + elapsed
        self._clock = now
        return elapsed

    def rounded(self, digits: int = 6) -> dict[str, float]:
        """The seconds per phase rounded to ``digits`` decimals, in the order phases ended."""
        return {phase: round(s, digits) for phase, s in self.seconds.items()}
