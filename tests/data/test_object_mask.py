"""The object mask of a tabletop depth image against independently computed scenes."""

import numpy as np
import pytest

from simgrasp.data import write_bar_dataset
from simgrasp.data.object_mask import object_mask, table_inverse_depth


def tilted_table_depth(h=240, w=320, f=300.0, tilt_deg=30.0, distance_m=0.9):
    """Depth [m] along the optical axis of a pinhole camera (focal f px, principal point at the
    image centre) looking at a plane turned ``tilt_deg`` about the camera's x axis and a little
    about its y axis, by ray casting; returns the depth and the plane's inverse-depth
    coefficients (a, b, c)."""
    t = np.deg2rad(tilt_deg)
    normal = np.array([0.1, np.sin(t), np.cos(t)]) / np.linalg.norm([0.1, np.sin(t), np.cos(t)])
    v, u = np.mgrid[0:h, 0:w].astype(float)
    cx, cy = (w - 1) / 2.0, (h - 1) / 2.0
    rays = np.stack([(u - cx) / f, (v - cy) / f, np.ones_like(u)], axis=-1)  # z = 1 per ray
    depth = distance_m / (rays @ normal)  # the ray's point n . X = d has z = d / (n . ray)
    a, b = normal[0] / (f * distance_m), normal[1] / (f * distance_m)
    c = (normal[2] - normal[0] * cx / f - normal[1] * cy / f) / distance_m
    return depth.astype(np.float32), np.array([a, b, c])


def test_a_tilted_table_is_fitted_and_what_stands_in_front_of_it_is_the_mask():
    depth, coefficients = tilted_table_depth()
    truth = np.zeros(depth.shape, dtype=bool)
    truth[60:120, 40:100] = True  # a box 4 cm tall (in depth)
    truth[150:160, 200:300] = True  # a thin flat tool 1.5 cm tall
    raised = depth.copy()
    raised[60:120, 40:100] -= 0.04
    raised[150:160, 200:300] -= 0.015
    holes = np.zeros(depth.shape, dtype=bool)
    holes[::7, ::11] = True  # sensor holes, on table and objects alike
    raised[holes] = np.nan
    np.testing.assert_allclose(table_inverse_depth(raised), coefficients, rtol=1e-4, atol=1e-9)
    mask = object_mask(raised)
    np.testing.assert_array_equal(mask, truth & ~holes)


def test_a_slight_bump_under_the_clearance_is_table():
    depth, _ = tilted_table_depth()
    depth[10:20, 10:20] -= 0.005
    assert not object_mask(depth).any()
    assert object_mask(depth, clearance_m=0.002)[10:20, 10:20].all()


def test_the_bars_of_the_generated_dataset_are_their_masks(tmp_path):
    dataset = write_bar_dataset(tmp_path / "bars", 3, np.random.default_rng(2))
    for index in range(3):
        sample = dataset[index]
        bar = sample.depth_m < sample.depth_m.max()  # the generator's bar polygon
        assert bar.sum() > 1000
        np.testing.assert_array_equal(object_mask(sample.depth_m), bar)


def test_an_image_without_valid_depth_is_refused():
    with pytest.raises(ValueError, match="at least 3 valid pixels"):
        table_inverse_depth(np.full((4, 4), np.nan, dtype=np.float32))
