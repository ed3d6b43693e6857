"""The shipped detector as a policy: pinned threads make its output independent of the
machine's thread count."""

import numpy as np
import torch

from simgrasp.camera_model import CameraIntrinsics
from simgrasp.policies.base import View
from simgrasp.policies.learned import DETECTOR_THREADS
from simgrasp.policies.registry import DEFAULT_CHECKPOINT, make_policy


def _view() -> View:
    """A 320 x 320 view of a lighter bar on a darker plane 1 m away, 3 cm closer."""
    rng = np.random.default_rng(0)
    rgb = np.full((320, 320, 3), 90, dtype=np.uint8)
    depth_m = np.full((320, 320), 1.0, dtype=np.float32)
    rgb[140:180, 110:210] = 200
    depth_m[140:180, 110:210] = 0.97
    rgb = np.clip(rgb + rng.integers(-8, 9, rgb.shape), 0, 255).astype(np.uint8)
    intrinsics = CameraIntrinsics.from_fovy(320, 320, 20.0)
    return View(rgb, depth_m, intrinsics)


def test_the_policy_pins_torch_threads_and_its_output_is_identical_whatever_they_were():
    view, rng = _view(), np.random.default_rng(0)
    results = []
    for threads_before in (2, 1):
        torch.set_num_threads(threads_before)
        policy = make_policy(str(DEFAULT_CHECKPOINT))
        assert torch.get_num_threads() == DETECTOR_THREADS
        results.append(policy(view, rng))
    assert len(results[0]) >= 1
    np.testing.assert_array_equal(results[0].rects, results[1].rects)
    np.testing.assert_array_equal(results[0].scores, results[1].scores)
