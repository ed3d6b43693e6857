"""The detector input (RGD normalisation, holes) and the centre crop."""

import numpy as np
import pytest

from simgrasp.detectors.common.input import centre_crop, make_detector_input, normalise_depth
from simgrasp.errors import UserError


def test_rgd_replaces_blue_by_min_max_depth_with_holes_far():
    rgb = np.full((2, 3, 3), 7, dtype=np.uint8)
    depth = np.array([[0.5, 0.6, np.nan], [0.7, 0.0, 0.55]], dtype=np.float32)
    out = make_detector_input(rgb, depth, "rgd")
    # min 0.5, max 0.7 (holes, 0 m and NaN, count as 0.7): 0.6 -> 127.5 -> 128, 0.55 -> 64
    np.testing.assert_array_equal(out[..., 2], [[0, 128, 255], [255, 255, 64]])
    np.testing.assert_array_equal(out[..., :2], 7)
    assert out.dtype == np.uint8 and rgb[0, 0, 2] == 7  # the input is not modified


def test_depth_normalisation_edge_cases():
    assert not normalise_depth(np.full((2, 2), np.nan)).any()
    assert not normalise_depth(np.full((2, 2), 0.8)).any()


def test_rgb_mode_ignores_depth_and_bad_modes_list_the_valid_ones():
    rgb = np.random.default_rng(0).integers(0, 255, (4, 5, 3), dtype=np.uint8)
    np.testing.assert_array_equal(make_detector_input(rgb, None, "rgb"), rgb)
    with pytest.raises(UserError, match="valid modes: rgb, rgd"):
        make_detector_input(rgb, None, "depth")
    with pytest.raises(ValueError, match="depth_m of shape"):
        make_detector_input(rgb, np.zeros((3, 3)), "rgd")


def test_centre_crop_offsets_and_padding():
    image = np.arange(6 * 8).reshape(6, 8, 1)
    crop, offset = centre_crop(image, 4)
    np.testing.assert_array_equal(offset, [2, 1])
    np.testing.assert_array_equal(crop[..., 0], image[1:5, 2:6, 0])
    padded, offset = centre_crop(image, 10)
    np.testing.assert_array_equal(offset, [-1, -2])
    # crop pixel (row, col) shows image pixel (row + offset_y, col + offset_x).
    np.testing.assert_array_equal(padded[2:8, 1:9, 0], image[..., 0])
    assert padded[:2].sum() == 0 and padded[:, 0].sum() == 0
