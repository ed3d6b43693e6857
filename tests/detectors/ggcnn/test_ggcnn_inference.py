"""Decoding GG-CNN maps: target maps -> peaks -> rectangles round-trips; peak rules; the
detector's crop offset and top-1."""

import numpy as np
import torch

from simgrasp.detectors.common.input import centre_crop, make_detector_input
from simgrasp.detectors.ggcnn import (
    GGCNN,
    GGCNNConfig,
    GGCNNDetector,
    grasp_maps,
    grasps_from_maps,
)
from simgrasp.detectors.ggcnn.inference import PeakConfig, quality_peaks
from simgrasp.grasp.rectangle import angle_difference_deg


def test_maps_of_known_rectangles_decode_back_to_them():
    # h = w / 2 (the decoder's convention) and centre thirds (w / 3 <= 10 px, h <= 15 px)
    # narrower than the Q blur's 8 px radius each side, so each blurred Q has one top, at
    # the centre; angles near both ends of [-90, 90) and exactly -90.
    rects = np.array(
        [
            [30.0, 30.0, 24.0, 12.0, -90.0],
            [90.0, 32.0, 30.0, 15.0, 89.0],
            [150.0, 30.0, 27.0, 13.5, -30.0],
            [40.0, 110.0, 30.0, 15.0, 45.0],
            [120.0, 120.0, 28.0, 14.0, 10.0],
        ]
    )
    found = grasps_from_maps(grasp_maps(rects, (160, 180), 150.0), 150.0)
    assert len(found) == len(rects)
    for rect in rects:
        match = np.argmin(np.linalg.norm(found.rects[:, :2] - rect[:2], axis=1))
        got = found.rects[match]
        np.testing.assert_allclose(got[:3], rect[:3], atol=1.0)
        assert got[3] == 0.5 * got[2]
        assert angle_difference_deg(got[4], rect[4]) <= 1.0
        assert -90.0 <= got[4] < 90.0
    assert np.all(found.scores > 0.9) and np.all(np.diff(found.scores) <= 0)


def test_peaks_keep_the_better_of_close_maxima_and_drop_weak_ones():
    quality = np.zeros((40, 40))
    quality[10, 10], quality[10, 15] = 0.9, 0.8  # 5 px apart: only the better one
    quality[30, 30] = 0.5  # 20 px from both: kept
    quality[30, 5] = 0.05  # below min_quality 0.1: dropped
    peaks = quality_peaks(quality, min_distance_px=10, min_quality=0.1, max_peaks=10)
    np.testing.assert_array_equal(peaks, [[10, 10], [30, 30]])
    assert len(quality_peaks(quality, 10, 0.1, max_peaks=1)) == 1


def test_the_global_maximum_is_always_a_peak():
    quality = np.zeros((20, 20))
    np.testing.assert_array_equal(quality_peaks(quality, 10, 0.1, 10), [[0, 0]])
    quality[7, 3] = 0.01
    np.testing.assert_array_equal(quality_peaks(quality, 10, 0.1, 10), [[7, 3]])
    plateau = np.ones((20, 20))  # ties: the first in row-major order, then > 10 px away
    np.testing.assert_array_equal(
        quality_peaks(plateau, 10, 0.1, 10), [[0, 0], [0, 11], [11, 0], [11, 11]]
    )


def test_a_zero_or_negative_width_decodes_to_one_pixel_and_h_follows_the_plate_ratio():
    # Regression: an untrained model's 0-px top-1 rectangles scored "correct", because
    # rotated_iou gives a zero-area rectangle inside a ground truth a Jaccard index of 3.
    maps = np.zeros((4, 30, 30))
    maps[0, 15, 15], maps[3] = 1.0, -0.5  # a negative width from a linear head
    found = grasps_from_maps(maps, 150.0, PeakConfig(plate_ratio=0.25))
    assert found.rects[0, 2] == 1.0 and found.rects[0, 3] == 0.25


def test_the_detector_shifts_rectangles_out_of_the_centre_crop_and_keeps_the_top_1():
    torch.manual_seed(0)
    detector = GGCNNDetector(GGCNN(GGCNNConfig(input_size_px=48)), "cpu")
    rng = np.random.default_rng(0)
    rgb = rng.integers(0, 255, (60, 70, 3), dtype=np.uint8)
    depth = rng.uniform(0.5, 0.6, (60, 70)).astype(np.float32)
    everything = detector.detect(rgb, depth, score_threshold=-1.0)
    top1 = detector.detect(rgb, depth, score_threshold=np.inf)
    assert len(top1) == 1 and 1 <= len(everything) <= 10
    crop, offset = centre_crop(make_detector_input(rgb, depth, "rgd"), 48)
    np.testing.assert_array_equal(offset, [11, 6])  # (70 - 48) // 2, (60 - 48) // 2
    in_crop = grasps_from_maps(detector.maps(crop[None, :, :, 2:3])[0], 150.0)
    np.testing.assert_allclose(everything.rects[:, :2], in_crop.rects[:, :2] + offset)
    np.testing.assert_array_equal(top1.rects, everything.rects[:1])
