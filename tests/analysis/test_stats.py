"""Wilson intervals and the exact McNemar test against independent computations."""

from __future__ import annotations

import math

import pytest

from simgrasp.analysis.stats import mcnemar_exact, wilson_interval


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
