"""The regression benchmark's tolerance: binomial spread below the baseline."""

from __future__ import annotations

import math

import pytest

from simgrasp.analysis.regression import judge, minimum_successes
from simgrasp.errors import UserError


def test_tolerance_is_the_binomial_lower_bound():
    # 40 / 48: p = 5/6, sd = sqrt(48 * 5/6 * 1/6) = 2.58; 2.33 sd = 6.01 -> at least 34.
    assert minimum_successes(40, 48) == math.ceil(40 - 2.33 * math.sqrt(48 * 5 / 6 / 6))
    assert minimum_successes(40, 48) == 34
    # A perfect baseline still tolerates one flip, not two.
    assert minimum_successes(48, 48) == 47
    assert minimum_successes(0, 48) == 0


def test_judge_passes_noise_and_fails_a_drop():
    assert judge(45, 48, 46, 48).passed
    assert not judge(38, 48, 46, 48).passed
    with pytest.raises(UserError):
        judge(10, 12, 46, 48)
