"""The statistics at their edges, against independent computations: the Agresti-Min
interval of a paired difference from its textbook form, its clamping, its refusal of an
empty trial list, and the Wilson interval's clamp and no-trial case."""

from __future__ import annotations

import math

import numpy as np
import pytest

from simgrasp.analysis.stats import paired_difference_interval, wilson_interval

#: Two-sided normal quantiles, from tables.
Z95 = 1.959963984540054
Z90 = 1.6448536269514722


def _agresti_min(gains: int, losses: int, trials: int, z: float) -> tuple[float, float]:
    """Agresti & Min (2005): add 1/2 to each of the four cells of the paired table (n + 2
    pairs), then the Wald interval of p_b - p_c with se^2 = (p_b + p_c - (p_b - p_c)^2) / n."""
    n = trials + 2
    p_b, p_c = (gains + 0.5) / n, (losses + 0.5) / n
    se = math.sqrt((p_b + p_c - (p_b - p_c) ** 2) / n)
    return p_b - p_c - z * se, p_b - p_c + z * se


@pytest.mark.parametrize(("gains", "losses", "trials"), [(1, 5, 48), (0, 0, 10), (7, 2, 20)])
def test_the_paired_interval_is_agresti_min(gains, losses, trials):
    low, high = paired_difference_interval(gains, losses, trials)
    assert (low, high) == pytest.approx(_agresti_min(gains, losses, trials, Z95), abs=1e-12)
    low90, high90 = paired_difference_interval(gains, losses, trials, confidence=0.90)
    assert (low90, high90) == pytest.approx(_agresti_min(gains, losses, trials, Z90), abs=1e-12)
    assert low < low90 < high90 < high


def test_hand_values_of_the_paired_interval():
    # 5 losses, 1 gain in 48 pairs: (1.5 - 5.5) / 50 = -0.08, half 1.96 sqrt(7 - 0.32) / 50
    low, high = paired_difference_interval(1, 5, 48)
    half = Z95 * math.sqrt(7.0 - 16.0 / 50.0) / 50.0
    assert low == pytest.approx(-0.08 - half, abs=1e-12)
    assert high == pytest.approx(-0.08 + half, abs=1e-12)
    assert (round(low, 4), round(high, 4)) == (-0.1813, 0.0213)


def test_the_paired_interval_is_clamped_to_minus_one_one():
    # every one of 3 pairs lost: the Wald interval reaches below -1 and is clamped there
    low, high = paired_difference_interval(0, 3, 3)
    unclamped = _agresti_min(0, 3, 3, Z95)
    assert unclamped[0] < -1.0 and low == -1.0
    assert high == pytest.approx(unclamped[1], abs=1e-12)
    low, high = paired_difference_interval(3, 0, 3)
    assert high == 1.0 and low == pytest.approx(_agresti_min(3, 0, 3, Z95)[0], abs=1e-12)


def test_the_paired_interval_needs_a_trial():
    with pytest.raises(ValueError, match="need at least one paired trial, got 0"):
        paired_difference_interval(0, 0, 0)
    assert paired_difference_interval(0, 0, 1)[0] < 0.0 < paired_difference_interval(0, 0, 1)[1]


def test_the_wilson_interval_without_trials_is_everything_and_is_clamped():
    assert wilson_interval(0, 0) == (0.0, 1.0)
    low, high = wilson_interval(0, 10)
    assert low == 0.0 and high == pytest.approx(Z95**2 / (10 + Z95**2), abs=1e-12)
    low, high = wilson_interval(10, 10)
    assert high == pytest.approx(1.0, abs=1e-12)
    assert low == pytest.approx(10 / (10 + Z95**2), abs=1e-12)


def test_the_interval_over_draws_takes_two_draws():
    from scipy.stats import t as student_t

    from simgrasp.analysis.stats import draw_mean_interval

    half = student_t.ppf(0.975, 1) * math.sqrt(0.005) / math.sqrt(2)  # sd of (0.8, 0.9)
    assert draw_mean_interval([0.8, 0.9]) == pytest.approx((0.85 - half, 1.0))  # clamped
    assert draw_mean_interval([0.84, 0.86])[0] == pytest.approx(0.85 - 12.706204736 * 0.01)


def _mdd(*args, **kwargs):
    from simgrasp.analysis.stats import minimum_detectable_difference

    return minimum_detectable_difference(*args, **kwargs)


def test_the_detectable_difference_refuses_what_is_out_of_range_saying_so():
    with pytest.raises(ValueError, match=r"^need trials >= 1 and a rate in \[0, 1\], got 0, 0.9$"):
        _mdd(0, 0.9)
    with pytest.raises(ValueError, match=r"got 200, 1.5$"):
        _mdd(200, 1.5)
    for alpha, power in ((0.0, 0.8), (1.0, 0.8), (1.5, 0.8), (0.05, 0.0), (0.05, 1.0), (0.05, 2)):
        with pytest.raises(ValueError, match=r"^alpha and power must lie in \(0, 1\), got "):
            _mdd(200, 0.9, alpha=alpha, power=power)
    with pytest.raises(ValueError, match="cannot detect any difference"):
        _mdd(1, 0.9)  # one trial is a valid size, too small to detect anything


def test_the_detectable_difference_at_the_ends_of_the_rate_range_and_its_symmetry():
    assert 0.0 < _mdd(200, 1.0) < 1.0
    assert _mdd(200, 1.0) == pytest.approx(_mdd(200, 0.0))
    assert 0.0 < _mdd(200, 0.5) < 1.0
    # few trials: the difference from 0.2 exceeds 0.2 (it is searched up to 0.8)
    assert _mdd(20, 0.2) == pytest.approx(_mdd(20, 0.8)) and _mdd(20, 0.2) > 0.2


def _power(*args):
    from simgrasp.analysis.stats import sign_test_power

    return sign_test_power(*args)


def test_the_sign_test_power_refuses_rates_that_do_not_fit_saying_so():
    for trials, drop, flip in ((0, 0.1, 0.1), (10, -0.1, 0.1), (10, 0.1, -0.1), (10, 0.5, 0.3)):
        with pytest.raises(ValueError, match=r"^need trials >= 1 and rates that fit in \[0, 1\]"):
            _power(trials, drop, flip, 0.05)
    assert _power(10, 0.5, 0.25, 0.05) > 0.0  # drop + 2 flips = 1 exactly: allowed
    assert 0.0 <= _power(1, 0.5, 0.1, 0.05) <= 1.0  # one trial: allowed
    assert _power(10, 0.0, 0.0, 0.05) == 0.0  # no discordant pair ever: no power


def test_the_sign_test_power_counts_one_discordant_pair_when_alpha_allows_it():
    # at alpha 0.5 a single loss rejects (p = 1/2): the brute force over every outcome
    from simgrasp.analysis.stats import sign_test_one_sided

    trials, drop, flip, alpha = 6, 0.2, 0.1, 0.5
    p_loss, p_gain = drop + flip, flip
    power = 0.0
    for losses in range(trials + 1):
        for gains in range(trials + 1 - losses):
            ways = math.comb(trials, losses) * math.comb(trials - losses, gains)
            rest = (1 - p_loss - p_gain) ** (trials - losses - gains)
            if sign_test_one_sided(losses, gains) <= alpha:
                power += ways * p_loss**losses * p_gain**gains * rest
    assert _power(trials, drop, flip, alpha) == pytest.approx(power, abs=1e-12)


def test_the_detectable_drop_is_the_first_step_with_the_power_by_a_linear_scan():
    from simgrasp.analysis.stats import minimum_detectable_drop

    for trials, flip, step in ((60, 0.03, 0.01), (120, 0.05, 0.02), (48, 0.0, 0.05)):
        first = next(
            k for k in range(1, int((1 - 2 * flip) / step + 1e-9) + 1)
            if _power(trials, k * step, flip, 0.05) >= 0.8
        )  # fmt: skip
        assert minimum_detectable_drop(trials, flip, 0.05, step=step) == round(first * step, 6)
    # the smallest step is detected: the answer is that step, not the next
    assert minimum_detectable_drop(100_000, 0.0, 0.05, step=0.05) == 0.05
    # a single step up to the largest drop: still searched
    assert minimum_detectable_drop(200, 0.2, 0.05, step=0.5) == 0.5
    drop = minimum_detectable_drop(240, 0.03, 0.05)  # the default step, 0.25 points
    assert drop is not None and round(drop / 0.0025, 6) == round(drop / 0.0025)
    assert _power(240, drop, 0.03, 0.05) >= 0.8 > _power(240, drop - 0.0025, 0.03, 0.05)


@pytest.mark.parametrize(
    ("trials", "drop", "flip", "alpha"),
    [(15, 0.1, 0.05, 0.05), (25, 0.15, 0.1, 0.01), (9, 0.3, 0.0, 0.2), (30, 0.05, 0.03, 0.05)],
)
def test_the_sign_test_power_is_the_brute_force_sum_over_every_outcome(trials, drop, flip, alpha):
    # Every (losses, gains) with its multinomial probability; rejected where scipy's exact
    # one-sided binomial test of losses among the discordant pairs gives p <= alpha.
    from scipy.stats import binomtest

    p_loss, p_gain = drop + flip, flip
    power = 0.0
    for losses in range(trials + 1):
        for gains in range(trials + 1 - losses):
            if losses + gains == 0:
                continue
            if binomtest(losses, losses + gains, 0.5, alternative="greater").pvalue > alpha:
                continue
            ways = math.comb(trials, losses) * math.comb(trials - losses, gains)
            rest = (1 - p_loss - p_gain) ** (trials - losses - gains)
            power += ways * p_loss**losses * p_gain**gains * rest
    assert _power(trials, drop, flip, alpha) == pytest.approx(power, abs=1e-12)


def test_the_largest_drop_is_searched_when_its_step_count_rounds_below_an_integer():
    from simgrasp.analysis.stats import minimum_detectable_drop

    # (1 - 2 * 0.2) / 0.2 is 2.9999999999999996 in floating point: three steps, not two;
    # on 10 trials at alpha 0.2 only the third (a drop of 0.6) has 80 % power.
    assert _power(10, 0.6, 0.2, 0.2) >= 0.8 > _power(10, 0.4, 0.2, 0.2)
    assert minimum_detectable_drop(10, 0.2, 0.2, step=0.2) == 0.6


def test_a_power_of_exactly_the_target_counts_as_detected():
    from simgrasp.analysis.stats import minimum_detectable_drop

    # One trial, no flips, alpha 1/2: a single loss rejects, so the power is the drop itself;
    # at a step of 0.4 the second step has a power of exactly 0.8.
    assert _power(1, 0.8, 0.0, 0.5) == 0.8
    assert minimum_detectable_drop(1, 0.0, 0.5, step=0.4) == 0.8


def test_the_wilson_upper_bound_of_all_successes_is_clamped_to_one():
    # 16 of 16: the formula's upper bound is 1 + 2e-16 in floating point
    assert wilson_interval(16, 16)[1] == 1.0
    assert wilson_interval(0, 16)[0] == 0.0


@pytest.mark.parametrize("alpha", [0.05, 0.01, 0.2, 2**-10, 11 / 1024, 0.5, 0.999])
def test_the_rejecting_loss_count_is_the_first_the_sign_test_rejects_by_a_scan(alpha):
    # 2**-10 and 11/1024 are tails of 10 pairs exactly (10 and 9 losses): rejected at equality
    from simgrasp.analysis.stats import rejecting_losses, sign_test_one_sided

    d = np.arange(1, 61)
    scanned = [
        next((c for c in range(n + 1) if sign_test_one_sided(c, n - c) <= alpha), n + 1)
        for n in d
    ]
    assert rejecting_losses(d, alpha).tolist() == scanned
    # each count alone too: its own bracket needs as many halvings as its own size says
    assert [int(rejecting_losses(np.array([n]), alpha)[0]) for n in d] == scanned
    if alpha == 2**-10:
        assert scanned[9] == 10 and scanned[8] == 10  # 9 pairs: not even 9 losses reject
    if alpha == 11 / 1024:
        assert scanned[9] == 9


def test_the_rejecting_loss_count_refuses_an_alpha_outside_0_1():
    from simgrasp.analysis.stats import rejecting_losses

    assert rejecting_losses(np.zeros(0, dtype=int), 0.05).shape == (0,)  # no counts, none

    for alpha in (0.0, 1.0, -0.1, 1.5):
        with pytest.raises(ValueError, match=r"^alpha must lie in \(0, 1\)"):
            rejecting_losses(np.arange(1, 5), alpha)
