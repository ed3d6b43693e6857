"""Pictures: grasps drawn where the rectangles are, videos and plots written."""

from __future__ import annotations

import imageio.v2 as imageio
import numpy as np
import pytest

from simgrasp.analysis.media import OPENING_RGB, PLATE_RGB, draw_grasps
from simgrasp.analysis.plots import plot_summary
from simgrasp.bench.runner import run_benchmark, trial_list
from simgrasp.policies import make_policy

pytestmark = pytest.mark.sim  # every test here drives MuJoCo


def test_edges_are_drawn_in_their_colours():
    image = np.zeros((100, 100, 3), dtype=np.uint8)
    drawn = draw_grasps(image, np.array([[50.0, 50.0, 40.0, 20.0, 0.0]]), chosen=0)
    # theta = 0: opening (w) edges horizontal at y = 40, 60; plates vertical at x = 30, 70.
    assert tuple(drawn[40, 50]) == OPENING_RGB and tuple(drawn[60, 50]) == OPENING_RGB
    assert tuple(drawn[50, 30]) == PLATE_RGB and tuple(drawn[50, 70]) == PLATE_RGB
    assert not drawn[50, 50].any()  # inside stays untouched
    assert not image.any()  # the input is not modified


def test_run_with_media_and_plot(box, tmp_path):
    run_dir = tmp_path / "run"
    summary = run_benchmark(
        trial_list([box], 1, 0), "oracle", make_policy("oracle"), run_dir, save_media=True
    )
    picture = imageio.imread(run_dir / "media" / "test_box_000_grasps.png")
    assert picture.shape == (320, 320, 3)
    frames = imageio.mimread(run_dir / "media" / "test_box_000.mp4", memtest=False)
    assert len(frames) > 25  # more than a second of video at 25 fps
    png = plot_summary(summary, tmp_path / "rates.png")
    assert imageio.imread(png).shape[0] > 100
