"""Anchor offsets at their edges: decode always returns theta in [-90, 90), the angle offset
is taken modulo 180 degrees, and encode/decode round trips hold by properties (hypothesis)
for rectangles and offsets of any angle."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from simgrasp.detectors.oriented_anchor.coding import PAPER_OFFSET_STD, OffsetCoder
from tests.hypothesis_settings import DETERMINISTIC

ONES = (1.0, 1.0, 1.0, 1.0, 1.0)


def test_the_angle_unit_is_90_over_k():
    assert OffsetCoder(k=4).angle_unit_deg == 22.5
    assert OffsetCoder(k=6).angle_unit_deg == 15.0
    assert PAPER_OFFSET_STD == (0.1, 0.1, 0.2, 0.2, 0.2)


def test_decode_hand_values_each_component():
    coder = OffsetCoder(k=4, std=ONES)
    anchor = np.array([[100.0, 50.0, 24.0, 12.0, -67.5]])
    offsets = np.array([[0.5, -0.25, np.log(2.0), np.log(0.5), 1.0]])
    # (100 + 0.5 * 24, 50 - 0.25 * 12, 24 * 2, 12 / 2, -67.5 + 22.5)
    np.testing.assert_allclose(
        coder.decode(offsets, anchor)[0], [112.0, 47.0, 48.0, 6.0, -45.0], rtol=1e-12
    )


def test_decode_hand_values_with_the_papers_standardisation():
    coder = OffsetCoder(k=4)
    anchor = np.array([[100.0, 50.0, 24.0, 12.0, 0.0]])
    offsets = np.array([[5.0, -2.5, np.log(2.0) / 0.2, np.log(0.5) / 0.2, 2.5]])
    # standardised back: (0.5, -0.25, log 2, log 0.5, 0.5) -> theta 0 + 0.5 * 22.5
    np.testing.assert_allclose(
        coder.decode(offsets, anchor)[0], [112.0, 47.0, 48.0, 6.0, 11.25], rtol=1e-12
    )


@pytest.mark.parametrize(
    ("anchor_deg", "offset_units", "expected_deg"),
    [
        (67.5, 1.0, -90.0),  # 90 is the same line as -90, and only -90 is in range
        (67.5, 1.5, -78.75),  # 101.25 -> -78.75
        (-67.5, -1.0, -90.0),  # exactly -90 stays
        (-67.5, -1.5, 78.75),  # -101.25 -> 78.75
        (22.5, 8.0, 22.5),  # a whole turn (8 x 22.5 = 180) later
        (0.0, -4.0, -90.0),
        (0.0, 3.9, 87.75),
    ],
)
def test_decode_wraps_theta_into_minus_90_to_90(anchor_deg, offset_units, expected_deg):
    coder = OffsetCoder(k=4, std=ONES)
    anchor = np.array([[10.0, 10.0, 20.0, 20.0, anchor_deg]])
    offsets = np.array([[0.0, 0.0, 0.0, 0.0, offset_units]])
    theta = coder.decode(offsets, anchor)[0, 4]
    assert theta == pytest.approx(expected_deg, abs=1e-12)
    assert -90.0 <= theta < 90.0


def test_encode_takes_the_angle_offset_modulo_180_both_ways():
    coder = OffsetCoder(k=4, std=ONES)
    anchor = np.array([[0.0, 0.0, 24.0, 24.0, 67.5], [0.0, 0.0, 24.0, 24.0, -67.5]])
    gt = np.array([[0.0, 0.0, 24.0, 24.0, -89.0], [0.0, 0.0, 24.0, 24.0, 89.0]])
    # -89 - 67.5 = -156.5 -> 23.5;  89 + 67.5 = 156.5 -> -23.5 (in units of 22.5)
    np.testing.assert_allclose(coder.encode(gt, anchor)[:, 4], [23.5 / 22.5, -23.5 / 22.5])


# No subnormal floats: a detector built earlier in the session flushes them to zero
# process-wide (torch.set_flush_denormal), and hypothesis refuses to draw them then.
side_px = st.floats(1.0, 300.0, allow_subnormal=False)
any_angle_deg = st.floats(-720.0, 720.0, allow_subnormal=False)
rect = st.tuples(
    st.floats(-500.0, 500.0, allow_subnormal=False),
    st.floats(-500.0, 500.0, allow_subnormal=False),
    side_px,
    side_px,
    any_angle_deg,
)
k_value = st.sampled_from([1, 2, 4, 6, 8])
standardisation = st.sampled_from([PAPER_OFFSET_STD, ONES])


def _line_difference_deg(a_deg: float, b_deg: float) -> float:
    """The angle between two undirected lines [deg], computed from unit vectors."""
    a, b = np.radians(a_deg), np.radians(b_deg)
    return float(
        np.degrees(np.arccos(min(1.0, abs(np.cos(a) * np.cos(b) + np.sin(a) * np.sin(b)))))
    )


@settings(max_examples=300, **DETERMINISTIC)
@given(rect, rect, k_value, standardisation)
def test_decode_of_encode_is_the_rectangle_with_theta_in_range(r, a, k, std):
    coder = OffsetCoder(k=k, std=std)
    r, a = np.array([r]), np.array([a])
    back = coder.decode(coder.encode(r, a), a)[0]
    np.testing.assert_allclose(back[:4], r[0, :4], rtol=1e-9, atol=1e-9)
    assert -90.0 <= back[4] < 90.0
    assert _line_difference_deg(back[4], r[0, 4]) < 1e-5  # arccos near 0 loses digits


@settings(max_examples=300, **DETERMINISTIC)
@given(
    st.tuples(
        *[st.floats(-3.0, 3.0, allow_subnormal=False)] * 4,
        st.floats(-0.999, 0.999, allow_subnormal=False),
    ),
    rect,
    k_value,
    standardisation,
)
def test_encode_of_decode_is_the_offset_when_the_turn_is_within_90_degrees(t, a, k, std):
    coder = OffsetCoder(k=k, std=std)
    anchor = np.array([a])
    anchor[0, 4] = ((anchor[0, 4] + 90.0) % 180.0) - 90.0  # anchors have wrapped angles
    offsets = np.array([t], dtype=np.float64)
    # the angle offset as a fraction of +-90 deg, in standardised units
    offsets[0, 4] = t[4] * 90.0 / coder.angle_unit_deg / std[4]
    decoded = coder.decode(offsets, anchor)
    assert -90.0 <= decoded[0, 4] < 90.0
    np.testing.assert_allclose(coder.encode(decoded, anchor), offsets, rtol=1e-7, atol=1e-7)


@settings(max_examples=300, **DETERMINISTIC)
@given(st.floats(-50.0, 50.0, allow_subnormal=False), rect, k_value)
def test_decode_returns_theta_in_range_for_any_offset(t_theta, a, k):
    coder = OffsetCoder(k=k, std=ONES)
    anchor = np.array([a])
    theta = coder.decode(np.array([[0.0, 0.0, 0.0, 0.0, t_theta]]), anchor)[0, 4]
    assert -90.0 <= theta < 90.0
    assert _line_difference_deg(theta, a[4] + t_theta * 90.0 / k) < 1e-5


def test_targets_are_computed_in_float64_whatever_the_input_precision():
    # float32 values are exact in float64, so the float64 computation must not change at all
    rng = np.random.default_rng(3)
    rects = np.column_stack(
        [rng.uniform(0, 320, (50, 2)), rng.uniform(5, 80, (50, 2)), rng.uniform(-90, 90, 50)]
    )
    anchors = np.column_stack(
        [rng.uniform(0, 320, (50, 2)), rng.uniform(5, 80, (50, 2)), rng.uniform(-90, 90, 50)]
    )
    rects32, anchors32 = rects.astype(np.float32), anchors.astype(np.float32)
    coder = OffsetCoder(k=6)
    offsets = coder.encode(rects32, anchors32)
    assert offsets.dtype == np.float64
    np.testing.assert_array_equal(offsets, coder.encode(rects32.astype(np.float64), anchors32))
    np.testing.assert_array_equal(offsets, coder.encode(rects32, anchors32.astype(np.float64)))
    offsets32 = offsets.astype(np.float32)
    decoded = coder.decode(offsets32, anchors32)
    assert decoded.dtype == np.float64
    np.testing.assert_array_equal(decoded, coder.decode(offsets32.astype(np.float64), anchors32))
    np.testing.assert_array_equal(decoded, coder.decode(offsets32, anchors32.astype(np.float64)))
