"""Wilson intervals, the exact McNemar test and the minimum detectable difference against
independent computations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import norm

from simgrasp.analysis.stats import mcnemar_exact, minimum_detectable_difference, wilson_interval


def test_wilson_interval_known_values():
    # 8 of 10 at 95 %: the textbook Wilson interval is (0.4902, 0.9433).
    low, high = wilson_interval(8, 10)
    assert low == pytest.approx(0.4902, abs=1e-4)
    assert high == pytest.approx(0.9433, abs=1e-4)
    assert wilson_interval(0, 10)[0] == 0.0
    assert wilson_interval(10, 10)[1] == pytest.approx(1.0)


def test_mcnemar_matches_a_hand_computed_binomial_sum():
    # 1 vs 9 discordant pairs: p = 2 * sum_{k<=1} C(10, k) / 2^10 = 2 * 11 / 1024.
    assert mcnemar_exact(1, 9) == pytest.approx(22 / 1024)
    assert mcnemar_exact(9, 1) == pytest.approx(22 / 1024)
    assert mcnemar_exact(0, 0) == 1.0
    assert mcnemar_exact(5, 5) == pytest.approx(1.0)
    expected = 2 * sum(math.comb(20, k) for k in range(4)) / 2**20
    assert mcnemar_exact(3, 17) == pytest.approx(expected)


def test_minimum_detectable_difference_has_the_stated_power():
    # Independent check: simulate two policies of 120 trials each, the second worse by the
    # returned difference, and count how often a pooled two-proportion z-test at alpha 0.05
    # (|z| > 1.96) rejects; that fraction is the power, which should be 0.8.
    trials, rate = 120, 0.9
    delta = minimum_detectable_difference(trials, rate)
    rng = np.random.default_rng(0)
    a = rng.binomial(trials, rate, size=20_000)
    b = rng.binomial(trials, rate - delta, size=20_000)
    pooled = (a + b) / (2 * trials)
    se = np.sqrt(pooled * (1 - pooled) * 2 / trials)
    z = np.divide(a - b, trials * se, out=np.zeros(se.shape), where=se > 0)
    power = np.mean(np.abs(z) > norm.ppf(0.975))
    assert power == pytest.approx(0.8, abs=0.03)


def test_minimum_detectable_difference_shrinks_with_trials_and_refuses_too_few():
    assert 0 < minimum_detectable_difference(480, 0.9) < minimum_detectable_difference(120, 0.9)
    # Below 0.5 the alternative lies above the baseline, so rates p and 1 - p are symmetric.
    assert minimum_detectable_difference(120, 0.2) == pytest.approx(
        minimum_detectable_difference(120, 0.8)
    )
    with pytest.raises(ValueError, match="cannot detect any difference"):
        minimum_detectable_difference(3, 0.9)
