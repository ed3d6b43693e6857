"""The regression gate at its edge: the fewest losses that fail it fail it, one loss fewer
passes, and a p-value exactly at alpha fails ("worse at alpha" is ``p <= alpha``). The
p-values are computed independently, as binomial tail sums with :func:`math.comb`."""

from __future__ import annotations

import math

import pytest

from simgrasp.analysis.record import TrialRecord
from simgrasp.analysis.regression import ALPHA, judge, outcomes_of
from simgrasp.analysis.stats import minimum_detectable_drop
from simgrasp.errors import UserError


def _tail_p(losses: int, gains: int) -> float:
    """``P(X >= losses)`` for ``X ~ Binomial(losses + gains, 1/2)``, summed by hand."""
    n = losses + gains
    return sum(math.comb(n, k) for k in range(losses, n + 1)) / 2**n


def _paired(trials: int, losses: int, gains: int, both: int):
    """Candidate and baseline outcomes of ``trials`` paired trials: ``losses`` only the
    baseline succeeded on, ``gains`` only the candidate, ``both`` both; the rest neither."""
    keys = [(f"object_{i // 2}", i % 2) for i in range(trials)]
    baseline, candidate = {}, {}
    for index, key in enumerate(keys):
        loss = index < losses
        gain = losses <= index < losses + gains
        shared = losses + gains <= index < losses + gains + both
        baseline[key] = loss or shared
        candidate[key] = gain or shared
    return candidate, baseline


def _fewest_failing_losses(gains: int, alpha: float) -> int:
    """The smallest loss count whose p-value is at most ``alpha`` with ``gains`` gains."""
    losses = 0
    while _tail_p(losses, gains) > alpha:
        losses += 1
    return losses


def test_the_gate_is_a_5_percent_one_sided_test():
    assert ALPHA == 0.05


@pytest.mark.parametrize("gains", [0, 1, 2, 5])
def test_the_fewest_losses_that_fail_fail_and_one_fewer_passes(gains):
    # with no gains: 4 losses give p = 1/16 > 0.05 (pass), 5 give 1/32 (fail)
    failing = _fewest_failing_losses(gains, ALPHA)
    if gains == 0:
        assert failing == 5
    at = judge(*_paired(48, failing, gains, 30))
    below = judge(*_paired(48, failing - 1, gains, 30))
    assert not at.passed and below.passed
    assert at.p_value == pytest.approx(_tail_p(failing, gains), rel=1e-9)
    assert below.p_value == pytest.approx(_tail_p(failing - 1, gains), rel=1e-9)
    assert (at.losses, at.gains, at.trials) == (failing, gains, 48)
    assert at.successes == 30 + gains and at.baseline_successes == 30 + failing
    assert at.change == pytest.approx((gains - failing) / 48)
    assert at.lost == sorted((f"object_{i // 2}", i % 2) for i in range(failing))


def test_a_p_value_exactly_at_alpha_fails():
    # one loss, no gain: p = 1/2 exactly; the gate passes only above alpha
    candidate, baseline = _paired(4, 1, 0, 2)
    assert judge(candidate, baseline, alpha=0.5).p_value == 0.5
    assert not judge(candidate, baseline, alpha=0.5).passed
    assert judge(candidate, baseline, alpha=0.5 - 1e-12).passed


def test_no_discordant_pair_always_passes():
    candidate, baseline = _paired(12, 0, 0, 7)
    verdict = judge(candidate, baseline)
    assert verdict.passed and verdict.p_value == 1.0 and verdict.lost == []
    assert verdict.change == 0.0


def test_gains_do_not_offset_losses_they_dilute_them():
    # 6 losses alone fail (p = 1/64); with 6 gains the sign test is even (p = 0.61): pass
    assert not judge(*_paired(24, 6, 0, 4)).passed
    balanced = judge(*_paired(24, 6, 6, 4))
    assert balanced.passed and balanced.p_value == pytest.approx(_tail_p(6, 6), rel=1e-9)


def test_the_lost_trials_are_named():
    candidate, baseline = _paired(6, 2, 1, 1)
    assert judge(candidate, baseline).lost == [("object_0", 0), ("object_0", 1)]


def test_a_run_of_other_trials_is_refused_naming_them():
    candidate, baseline = _paired(6, 0, 0, 3)
    del candidate[("object_2", 1)]
    with pytest.raises(UserError, match=r"missing \[\('object_2', 1\)\], extra \[\]"):
        judge(candidate, baseline)


def test_the_verdict_line_states_every_figure():
    # 48 pairs: 5 lost, 1 gained, 30 both. p = P(X >= 5 | 6 pairs) = 7/64 = 0.109;
    # change (31 - 35) / 48 = -8.3 points; Agresti-Min: (1.5 - 5.5) / 50 = -0.08,
    # half = 1.96 sqrt(7 - 16/50) / 50 = 0.1013
    candidate, baseline = _paired(48, 5, 1, 30)
    verdict = judge(candidate, baseline, alpha=0.05, flip_rate=0.03)
    half = 1.959963984540054 * math.sqrt(7.0 - 16.0 / 50.0) / 50.0
    assert verdict.change_interval == pytest.approx((-0.08 - half, -0.08 + half), abs=1e-12)
    drop = minimum_detectable_drop(48, 0.03, 0.05, 0.8)
    assert drop is not None and verdict.detectable_drop == drop
    assert verdict.line() == (
        "regression PASS: 31 / 48 successes against the baseline's 35 on the same trials "
        "(5 lost, 1 gained, one-sided sign test p = 0.109, alpha 0.05); change -8.3 points "
        f"[95 %: {100 * (-0.08 - half):+.1f}, {100 * (-0.08 + half):+.1f}]; this trial list "
        f"detects a drop of {100 * drop:.1f} points with 80 % power (equal policies "
        "disagreeing on 3 % of trials each way)"
    )
    assert "[95 %: -18.1, +2.1]" in verdict.line()
    failed = judge(*_paired(48, 6, 0, 30), alpha=0.05, flip_rate=0.03)
    assert failed.line().startswith("regression FAIL: 30 / 48 successes")


def test_the_verdict_line_says_no_drop_when_the_list_detects_none():
    verdict = judge(*_paired(4, 1, 0, 2), flip_rate=0.3)
    assert verdict.detectable_drop is None
    assert "detects a drop of no drop with 80 % power" in verdict.line()
    assert "disagreeing on 30 % of trials" in verdict.line()


def test_the_detectable_drop_follows_alpha_and_the_flip_rate():
    candidate, baseline = _paired(96, 0, 0, 60)
    for alpha, flip in ((0.05, 0.03), (0.01, 0.03), (0.05, 0.08)):
        verdict = judge(candidate, baseline, alpha=alpha, flip_rate=flip)
        assert verdict.detectable_drop == minimum_detectable_drop(96, flip, alpha, 0.8)
        assert (verdict.alpha, verdict.flip_rate) == (alpha, flip)
    drops = {judge(candidate, baseline, alpha=a).detectable_drop for a in (0.05, 0.01)}
    assert len(drops) == 2  # a stricter alpha needs a larger drop


def test_the_verdict_as_a_dict_has_lists_for_json():
    verdict = judge(*_paired(6, 2, 1, 1))
    record = verdict.to_dict()
    assert record["change_interval"] == list(verdict.change_interval)
    assert record["lost"] == [["object_0", 0], ["object_0", 1]]
    assert record["passed"] is verdict.passed and record["losses"] == 2


def test_a_refusal_names_at_most_three_missing_and_extra_trials():
    candidate, baseline = _paired(12, 0, 0, 3)
    for key in list(candidate)[:4]:
        del candidate[key]
    for trial in range(5):  # five extra trials: three are named
        candidate[("other", trial)] = True
    message = (
        r"^the run's trials are not the baseline's \(missing \[\('object_0', 0\), "
        r"\('object_0', 1\), \('object_1', 0\)\], extra \[\('other', 0\), \('other', 1\), "
        r"\('other', 2\)\]\); run regress with the baseline's trial list$"
    )
    with pytest.raises(UserError, match=message):
        judge(candidate, baseline)


def test_outcomes_of_rows_are_their_successes_by_key():
    rows = [
        TrialRecord("apple", "fruits", "familiar", t, t, "p", "ideal", 0.1, success=t == 1)
        for t in range(3)
    ]
    assert outcomes_of(rows) == {("apple", 0): False, ("apple", 1): True, ("apple", 2): False}
