"""Honest statistics for success rates: Wilson intervals, the exact McNemar test, and the
smallest difference a comparison of a given size can detect."""

from __future__ import annotations

import math

from scipy.optimize import brentq
from scipy.stats import binomtest, norm


def wilson_interval(successes: int, trials: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval ``(low, high)`` of a binomial proportion; ``(0, 1)`` for no trials."""
    if trials == 0:
        return 0.0, 1.0
    z = float(norm.ppf(0.5 + confidence / 2))
    p = successes / trials
    denominator = 1 + z * z / trials
    centre = (p + z * z / (2 * trials)) / denominator
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denominator
    return max(0.0, centre - half), min(1.0, centre + half)


def mcnemar_exact(only_a: int, only_b: int) -> float:
    """Two-sided exact McNemar p-value for paired outcomes.

    ``only_a``: pairs where A succeeded and B failed; ``only_b``: the reverse. Under the null
    hypothesis the discordant pairs split 50/50, so the test is a binomial test on them.
    """
    discordant = only_a + only_b
    if discordant == 0:
        return 1.0
    return float(binomtest(only_a, discordant, 0.5, alternative="two-sided").pvalue)


def _trials_needed(baseline_rate: float, delta: float, alpha: float, power: float) -> float:
    """Trials per policy for a two-sided two-proportion z-test at ``alpha`` to tell
    ``baseline_rate`` from ``baseline_rate - delta`` (``+ delta`` below 0.5) with ``power``."""
    p1 = baseline_rate
    p2 = p1 - delta if p1 >= 0.5 else p1 + delta
    p_mean = (p1 + p2) / 2
    z_alpha = float(norm.ppf(1 - alpha / 2))
    z_power = float(norm.ppf(power))
    spread = z_alpha * math.sqrt(2 * p_mean * (1 - p_mean)) + z_power * math.sqrt(
        p1 * (1 - p1) + p2 * (1 - p2)
    )
    return spread * spread / (delta * delta)


def minimum_detectable_difference(
    trials: int, baseline_rate: float, alpha: float = 0.05, power: float = 0.8
) -> float:
    """The smallest difference in success rate (a fraction, 0.1 = 10 points) between two
    policies, each run on ``trials`` trials, that a two-sided test at level ``alpha`` detects
    with probability ``power``.

    Uses the normal approximation for two independent proportions: ``delta`` solves
    ``n = (z_{1-alpha/2} sqrt(2 p q) + z_power sqrt(p1 q1 + p2 q2))^2 / delta^2`` with
    ``p1 = baseline_rate``, ``p2 = p1 - delta`` (``p1 + delta`` if ``p1 < 0.5``, so ``p2``
    stays in [0, 1]), ``p = (p1 + p2) / 2`` and ``q = 1 - p``. The required ``n`` falls
    monotonically with ``delta``, so the root is unique.

    The paired McNemar test that :mod:`simgrasp.analysis.compare` runs on the same trial list
    is usually more powerful than this independent-samples test (the pairing removes the
    variation between trials), so the figure is conservative: an upper bound on what the
    comparison can detect.

    Raises:
        ValueError: ``trials`` < 1, ``baseline_rate`` outside [0, 1], ``alpha`` or ``power``
            outside (0, 1), or so few trials that not even the largest possible difference
            (``p2`` at 0 or 1) reaches ``power``.
    """
    if trials < 1 or not 0.0 <= baseline_rate <= 1.0:
        raise ValueError(f"need trials >= 1 and a rate in [0, 1], got {trials}, {baseline_rate}")
    if not (0.0 < alpha < 1.0 and 0.0 < power < 1.0):
        raise ValueError(f"alpha and power must lie in (0, 1), got {alpha}, {power}")
    largest = baseline_rate if baseline_rate >= 0.5 else 1.0 - baseline_rate
    if _trials_needed(baseline_rate, largest, alpha, power) > trials:
        raise ValueError(
            f"{trials} trials per policy cannot detect any difference from a rate of "
            f"{baseline_rate:.3g} with power {power:g} at alpha {alpha:g}"
        )
    return float(
        brentq(
            lambda delta: _trials_needed(baseline_rate, delta, alpha, power) - trials,
            1e-9,
            largest,
            xtol=1e-10,
        )
    )
