"""Detector decoding: rotated NMS vs a brute-force reference, top-1 always, image mapping."""

import numpy as np
import torch

from simgrasp.data import draw_bar
from simgrasp.detectors.oriented_anchor.config import DetectorConfig
from simgrasp.detectors.oriented_anchor.inference import Detector
from simgrasp.detectors.oriented_anchor.model import GraspNet
from simgrasp.detectors.oriented_anchor.nms import rotated_nms
from simgrasp.grasp.rectangle import rotated_iou


def _greedy_nms(rects, scores, threshold):
    order = list(np.argsort(-scores))
    keep = []
    while order:
        best = order.pop(0)
        keep.append(best)
        order = [
            i for i in order if rotated_iou(rects[best][None], rects[i][None])[0, 0] <= threshold
        ]
    return np.array(keep)


def test_rotated_nms_matches_greedy_reference():
    rng = np.random.default_rng(0)
    rects = np.column_stack(
        [rng.uniform(0, 60, (80, 2)), rng.uniform(10, 40, (80, 2)), rng.uniform(-90, 90, 80)]
    )
    scores = rng.random(80)
    for threshold in (0.1, 0.3, 0.5):
        np.testing.assert_array_equal(
            rotated_nms(rects, scores, threshold), _greedy_nms(rects, scores, threshold)
        )


def _detector():
    torch.manual_seed(0)
    return Detector(GraspNet(DetectorConfig()).eval(), "cpu")


def test_detections_sorted_with_top1_even_below_threshold():
    detector = _detector()
    rgb, depth, _ = draw_bar(np.random.default_rng(1))
    only = detector.detect(rgb, depth, score_threshold=2.0)
    assert len(only) == 1 and only.rects.shape == (1, 5)
    many = detector.detect(rgb, depth, score_threshold=0.0)
    assert len(many) > 1 and np.all(np.diff(many.scores) <= 0)
    np.testing.assert_array_equal(many.rects[0], only.rects[0])
    assert many.rects.dtype == np.float64 and many.scores.dtype == np.float64
    batch = detector.detect_batch([rgb, rgb], [depth, depth], score_threshold=0.0)
    np.testing.assert_allclose(batch[1].rects, many.rects, atol=1e-4)


def test_larger_images_are_centre_cropped_and_mapped_back():
    detector = _detector()
    rgb, depth, _ = draw_bar(np.random.default_rng(2))
    big_rgb = np.zeros((400, 480, 3), dtype=np.uint8)
    big_depth = np.full((400, 480), np.nan, dtype=np.float32)
    # The 320 centre crop of a 400 x 480 image starts at x0 = 80, y0 = 40.
    big_rgb[40:360, 80:400] = rgb
    big_depth[40:360, 80:400] = depth
    small = detector.detect(rgb, depth, score_threshold=0.0)
    big = detector.detect(big_rgb, big_depth, score_threshold=0.0)
    np.testing.assert_allclose(big.rects, small.rects + [80, 40, 0, 0, 0], atol=1e-9)
    assert detector.input_mode == "rgd"


def test_nested_rectangle_below_threshold_is_kept():
    # OpenCV's NMSBoxesRotated calls a rectangle inside another IoU 1 and drops it.
    big = [30.0, 30.0, 40.0, 30.0, 10.0]
    small = [30.0, 30.0, 12.0, 12.0, -60.0]  # IoU 144 / 1200 = 0.12
    np.testing.assert_array_equal(
        rotated_nms(np.array([big, small]), np.array([0.9, 0.8]), 0.3), [0, 1]
    )
