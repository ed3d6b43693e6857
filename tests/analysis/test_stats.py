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


def test_the_interval_over_draws_is_students_t_on_their_rates():
    from scipy.stats import t as student_t

    from simgrasp.analysis.stats import draw_mean_interval

    rates = [0.90, 0.74, 0.86, 0.83, 0.88]
    mean, sd = np.mean(rates), np.std(rates, ddof=1)
    half = student_t.ppf(0.975, 4) * sd / math.sqrt(5)
    assert draw_mean_interval(rates) == pytest.approx((mean - half, mean + half))
    assert draw_mean_interval([1.0, 1.0, 0.98])[1] == 1.0  # clamped
    with pytest.raises(ValueError, match="at least 2 draws"):
        draw_mean_interval([0.9])


def test_the_one_sided_sign_test_is_a_binomial_tail():
    from simgrasp.analysis.stats import sign_test_one_sided

    assert sign_test_one_sided(5, 0) == pytest.approx(1 / 32)
    assert sign_test_one_sided(0, 5) == pytest.approx(1.0)
    tail = sum(math.comb(22, k) for k in range(17, 23)) / 2**22
    assert sign_test_one_sided(17, 5) == pytest.approx(tail)
    assert sign_test_one_sided(0, 0) == 1.0


def test_the_sign_test_power_matches_a_sum_over_every_outcome():
    from simgrasp.analysis.stats import sign_test_one_sided, sign_test_power

    trials, drop, flip, alpha = 30, 0.1, 0.05, 0.05
    p_loss, p_gain = drop + flip, flip
    power = 0.0
    for losses in range(trials + 1):
        for gains in range(trials + 1 - losses):
            ways = math.comb(trials, losses) * math.comb(trials - losses, gains)
            p = ways * p_loss**losses * p_gain**gains * (1 - p_loss - p_gain) ** (
                trials - losses - gains
            )
            if sign_test_one_sided(losses, gains) <= alpha:
                power += p
    assert sign_test_power(trials, drop, flip, alpha) == pytest.approx(power, abs=1e-12)


def test_the_detectable_drop_is_the_first_with_the_power():
    from simgrasp.analysis.stats import minimum_detectable_drop, sign_test_power

    drop = minimum_detectable_drop(240, 0.02, 0.05, step=0.005)
    assert drop is not None
    assert sign_test_power(240, drop, 0.02, 0.05) >= 0.8
    assert sign_test_power(240, drop - 0.005, 0.02, 0.05) < 0.8
    assert minimum_detectable_drop(3, 0.3, 0.05) is None
