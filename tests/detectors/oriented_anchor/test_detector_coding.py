"""Offset encoding (Eq. 2) and decoding (Eq. 1): hand values and the round trip."""

import numpy as np
import pytest

from simgrasp.detectors.oriented_anchor.coding import OffsetCoder
from simgrasp.grasp.rectangle import angle_difference_deg


def _random(rng, n):
    return np.column_stack(
        [rng.uniform(0, 320, (n, 2)), rng.uniform(5, 80, (n, 2)), rng.uniform(-90, 90, n)]
    )


def test_encode_hand_values():
    coder = OffsetCoder(k=4)
    anchor = np.array([[100.0, 50.0, 24.0, 24.0, -67.5]])
    gt = np.array([[112.0, 44.0, 48.0, 12.0, -56.25]])
    # ((12/24)/0.1, (-6/24)/0.1, log 2 / 0.2, log 0.5 / 0.2, (11.25/22.5)/0.2)
    expected = [5.0, -2.5, np.log(2) / 0.2, np.log(0.5) / 0.2, 2.5]
    np.testing.assert_allclose(coder.encode(gt, anchor)[0], expected)


def test_angle_offset_is_taken_modulo_180():
    coder = OffsetCoder(k=4, std=(1, 1, 1, 1, 1))
    anchor = np.array([[0.0, 0.0, 24.0, 24.0, -67.5]])
    gt = np.array([[0.0, 0.0, 24.0, 24.0, 89.0]])
    assert coder.encode(gt, anchor)[0, 4] == pytest.approx(-23.5 / 22.5)


@pytest.mark.parametrize("k", [4, 6, 8])
def test_round_trip(k):
    rng = np.random.default_rng(k)
    coder = OffsetCoder(k=k)
    rects, anchors = _random(rng, 500), _random(rng, 500)
    back = coder.decode(coder.encode(rects, anchors), anchors)
    np.testing.assert_allclose(back[:, :4], rects[:, :4], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(angle_difference_deg(back[:, 4], rects[:, 4]), 0, atol=1e-9)
    # And the other way, for angle offsets within +-90 deg.
    offsets = rng.normal(size=(500, 5))
    offsets[:, 4] = rng.uniform(-0.99, 0.99, 500) * (90 / (90 / k)) / coder.std[4]
    np.testing.assert_allclose(
        coder.encode(coder.decode(offsets, anchors), anchors), offsets, atol=1e-9
    )
