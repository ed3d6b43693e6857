"""Augmentation keeps rectangles consistent with the image."""

import cv2
import numpy as np
import pytest

from simgrasp.data import AugmentConfig, apply_transform, augment, crop_transform
from simgrasp.grasp.rectangle import angle_difference_deg, rectangle_corners


def _draw(shape, rect):
    image = np.zeros(shape, dtype=np.uint8)
    cv2.fillPoly(image, [np.rint(rectangle_corners(rect[None])[0]).astype(np.int32)], 255)
    return image


def _scaled(rect, delta):
    return np.array([rect[0], rect[1], rect[2] + delta, rect[3] + delta, rect[4]])


@pytest.mark.parametrize("seed", range(8))
def test_augmented_rectangle_covers_the_drawn_pixels(seed):
    rng = np.random.default_rng(seed)
    # Centre within 60 px of the image centre: the crop moves by <= 50 px, so it stays inside.
    centre = np.array([319.5, 239.5]) + rng.uniform(-60, 60, 2)
    rect = np.array([*centre, rng.uniform(40, 80), rng.uniform(20, 40), rng.uniform(-90, 90)])
    image = _draw((480, 640), rect)
    crop, rects = augment(image, rect[None], AugmentConfig(), rng)
    assert crop.shape == (320, 320) and len(rects) == 1
    moved = rects[0]
    np.testing.assert_allclose(moved[2:4], rect[2:4], atol=1e-9)  # rigid map: same sides
    bright = crop > 127
    inside_shrunk = _draw((320, 320), _scaled(moved, -3)) > 0
    inside_grown = _draw((320, 320), _scaled(moved, +3)) > 0
    assert bright[inside_shrunk].all()  # the rectangle's interior is the drawn bar
    assert not bright[~inside_grown].any()  # and nothing drawn lies outside it


def test_flips_and_rotation_change_theta_as_stated():
    rect = np.array([[319.5, 239.5, 40.0, 10.0, 20.0]])
    for flip_x, flip_y, rotation, expected in [
        (False, False, 15.0, 35.0),
        (True, False, 0.0, -20.0),
        (False, True, 0.0, -20.0),
        (True, True, 0.0, 20.0),
    ]:
        transform = crop_transform((480, 640), 320, (0, 0), rotation, flip_x, flip_y)
        _, out = apply_transform(np.zeros((480, 640), np.uint8), rect, transform, 320)
        np.testing.assert_allclose(out[0, :2], [159.5, 159.5], atol=1e-9)
        assert angle_difference_deg(out[0, 4], expected) < 1e-9


def test_identity_crop_is_the_centre_crop_and_drops_outside_rectangles():
    image = np.random.default_rng(0).integers(0, 255, (480, 640, 3), dtype=np.uint8)
    rects = np.array([[320.0, 240.0, 30, 10, 0], [50.0, 240.0, 30, 10, 0]])
    crop, kept = apply_transform(image, rects, crop_transform((480, 640), 320), 320)
    np.testing.assert_array_equal(crop, image[80:400, 160:480])
    np.testing.assert_allclose(kept, [[160.0, 160.0, 30, 10, 0]], atol=1e-9)
