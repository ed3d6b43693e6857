"""Honest statistics for success rates: Wilson intervals, intervals over calibration draws,
the exact McNemar and one-sided sign tests on paired trials, and the smallest difference a
comparison or a regression gate of a given size can detect."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from scipy.optimize import brentq
from scipy.stats import binom, binomtest, norm
from scipy.stats import t as student_t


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


def draw_mean_interval(rates: Sequence[float], confidence: float = 0.95) -> tuple[float, float]:
    """Interval ``(low, high)`` of a success rate measured over several calibration draws.

    The trials of one draw share its calibration error, so they are not independent: the
    draws are the units. ``rates`` are the per-draw success rates (equal trial counts per
    draw); the interval is Student's t on their mean, ``mean ± t_{K-1} sd / sqrt(K)``, which
    holds whatever the split of the variance between draws and trials. Clamped to [0, 1].

    Raises:
        ValueError: fewer than two draws (a single draw says nothing of the variation
            between draws; use :func:`wilson_interval` and say so).
    """
    k = len(rates)
    if k < 2:
        raise ValueError(f"an interval over draws needs at least 2 draws, got {k}")
    mean = sum(rates) / k
    sd = math.sqrt(sum((r - mean) ** 2 for r in rates) / (k - 1))
    half = float(student_t.ppf(0.5 + confidence / 2, k - 1)) * sd / math.sqrt(k)
    return max(0.0, mean - half), min(1.0, mean + half)


def sign_test_one_sided(losses: int, gains: int) -> float:
    """One-sided exact p-value that a candidate is worse than its baseline on paired trials.

    ``losses``: trials the baseline succeeded on and the candidate failed; ``gains``: the
    reverse. Under the null (no change) each discordant pair is a loss with probability 1/2,
    so ``p = P(X >= losses)``, ``X ~ Binomial(losses + gains, 1/2)``; 1.0 without discordant
    pairs.
    """
    discordant = losses + gains
    if discordant == 0:
        return 1.0
    return float(binomtest(losses, discordant, 0.5, alternative="greater").pvalue)


def paired_difference_interval(
    gains: int, losses: int, trials: int, confidence: float = 0.95
) -> tuple[float, float]:
    """Agresti–Min interval ``(low, high)`` of the paired difference in success rate
    (candidate minus baseline, a fraction) from the discordant counts of ``trials`` pairs:
    the Wald interval after adding 1/2 to each of the four cells."""
    if trials < 1:
        raise ValueError(f"need at least one paired trial, got {trials}")
    z = float(norm.ppf(0.5 + confidence / 2))
    n = trials + 2.0
    b, c = gains + 0.5, losses + 0.5
    diff = (b - c) / n
    half = z * math.sqrt(max((b + c) - (b - c) ** 2 / n, 0.0)) / n
    return max(-1.0, diff - half), min(1.0, diff + half)


def sign_test_power(trials: int, drop: float, flip_rate: float, alpha: float) -> float:
    """Probability that :func:`sign_test_one_sided` on ``trials`` pairs rejects at ``alpha``
    when the candidate is ``drop`` worse (a fraction).

    Model: every trial is a loss with probability ``drop + flip_rate`` and a gain with
    probability ``flip_rate``, independently (``flip_rate``: how often two policies of equal
    quality disagree in each direction); the rejection region of each discordant count is
    exact.
    """
    if trials < 1 or not (0.0 <= drop and 0.0 <= flip_rate and drop + 2 * flip_rate <= 1.0):
        raise ValueError(f"need trials >= 1 and rates that fit in [0, 1], got {drop}, {flip_rate}")
    p_loss, p_gain = drop + flip_rate, flip_rate
    p_discordant = p_loss + p_gain
    if p_discordant == 0.0:
        return 0.0
    d = np.arange(1, trials + 1)
    rejects = binom.sf(rejecting_losses(d, alpha) - 1, d, p_loss / p_discordant)
    return float(np.sum(binom.pmf(d, trials, p_discordant) * rejects))


def rejecting_losses(discordant: np.ndarray, alpha: float) -> np.ndarray:
    """For each discordant pair count ``d``, the smallest loss count ``c`` at which
    :func:`sign_test_one_sided` rejects at ``alpha``: ``P(X >= c) <= alpha`` with
    ``X ~ Binomial(d, 1/2)``; ``d + 1`` where no count rejects. Found by bisection on the
    exact tail, all counts at once (``c = 0`` never rejects for ``alpha < 1``; ``c = d + 1``
    always does, its tail being 0), in as many halvings as the widest bracket needs."""
    if not 0.0 < alpha < 1.0:
        raise ValueError(f"alpha must lie in (0, 1), got {alpha}")
    low, high = np.zeros_like(discordant), discordant + 1
    for _ in range(int(np.max(discordant, initial=0)).bit_length()):
        middle = (low + high) // 2
        rejects = binom.sf(middle - 1, discordant, 0.5) <= alpha
        low, high = np.where(rejects, low, middle), np.where(rejects, middle, high)
    return high


def minimum_detectable_drop(
    trials: int, flip_rate: float, alpha: float, power: float = 0.8, step: float = 0.0025
) -> float | None:
    """The smallest drop (a fraction, a multiple of ``step``) that
    :func:`sign_test_one_sided` on ``trials`` pairs detects with probability ``power`` under
    :func:`sign_test_power`'s model (found by bisection: the power rises with the drop);
    None if not even a drop to ``1 - 2 flip_rate`` is detected."""
    steps = int((1.0 - 2 * flip_rate) / step + 1e-9)

    def detected(k: int) -> bool:
        return sign_test_power(trials, k * step, flip_rate, alpha) >= power

    if steps < 1 or not detected(steps):
        return None
    return round(first_true(detected, 0, steps) * step, 6)


def first_true(holds: Callable[[int], bool], low: int, high: int) -> int:
    """The smallest ``k`` in ``(low, high]`` with ``holds(k)``, by bisection, for a monotone
    ``holds`` with ``holds(high)`` true and ``holds(low)`` false (or ``low`` below its domain)."""
    while high - low > 1:
        middle = (low + high) // 2
        low, high = (low, middle) if holds(middle) else (middle, high)
    return high
