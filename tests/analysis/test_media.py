"""Pictures: grasps drawn where the rectangles are, videos and plots written."""

from __future__ import annotations

from html.parser import HTMLParser

import imageio.v2 as imageio
import numpy as np
import pytest

from simgrasp.analysis.media import CAPTION_PX, FAINT, OPENING_RGB, PLATE_RGB, draw_grasps
from simgrasp.analysis.plots import plot_summary
from simgrasp.analysis.report import read_trials
from simgrasp.bench.runner import run_benchmark, trial_list
from simgrasp.grasp.outcome import Failure
from simgrasp.grasp.rectangle import Detections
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


def _low_scores(view, rng):
    """A policy whose only rectangle scores under 0.5: the paper executes nothing."""
    return Detections(np.array([[160.0, 160.0, 40.0, 20.0, 0.0]]), np.array([0.2]))


class _Page(HTMLParser):
    """The rows, image sources and filter options of an index.html."""

    def __init__(self) -> None:
        super().__init__()
        self.rows: list[str] = []
        self.images: list[str] = []
        self.options: list[str] = []

    def handle_starttag(self, tag, attrs):
        values = dict(attrs)
        if tag == "tr" and "data-outcome" in values:
            self.rows.append(values["data-outcome"])
        elif tag == "img":
            self.images.append(values["src"])
        elif tag == "option":
            self.options.append(values["value"])


def test_every_trial_gets_a_picture_and_a_row_of_the_index(box, tmp_path):
    run_dir = tmp_path / "run"
    summary = run_benchmark(
        trial_list([box], 1, 0), "oracle", make_policy("oracle"), run_dir, save_media=True
    )
    picture = imageio.imread(run_dir / "media" / "test_box_000.png")
    assert picture.shape == (320 + CAPTION_PX, 640, 3)  # RGB and depth side by side, a caption
    assert picture[320:].std() > 0  # the caption is written
    assert picture[:320, 320:].std() > 0  # the depth half shows the scene
    frames = imageio.mimread(run_dir / "media" / "test_box_000.mp4", memtest=False)
    assert len(frames) > 25  # more than a second of video at 25 fps
    png = plot_summary(summary, tmp_path / "rates.png")
    assert imageio.imread(png).shape[0] > 100
    # A trial that executes nothing still gets its picture (no video: nothing moved).
    quiet_dir = tmp_path / "no_candidate"
    run_benchmark(trial_list([box], 1, 0), "low", _low_scores, quiet_dir, save_media=True)
    (row,) = read_trials(quiet_dir)
    assert row.failure == Failure.NO_CANDIDATE and row.media == "media/test_box_000"
    assert imageio.imread(quiet_dir / "media" / "test_box_000.png").shape == picture.shape
    page = _Page()
    page.feed((quiet_dir / "index.html").read_text())
    assert page.rows == ["no_candidate"] and page.images == ["media/test_box_000.png"]
    assert page.options == ["all", "success", "failure", "no_candidate"]
    page = _Page()
    page.feed((run_dir / "index.html").read_text())
    assert page.rows == ["success"] and all((run_dir / src).is_file() for src in page.images)


def test_the_chosen_rectangle_is_bold_and_the_others_faint():
    image = np.zeros((100, 100, 3), dtype=np.uint8)
    rects = np.array([[50.0, 50.0, 40.0, 20.0, 0.0], [50.0, 50.0, 80.0, 60.0, 0.0]])
    drawn = draw_grasps(image, rects, chosen=0)
    assert tuple(drawn[40, 50]) == OPENING_RGB  # the chosen one at full colour
    faint = drawn[20, 50]  # the other's opening edge (y = 50 - 30)
    # At most FAINT of its colour (less where anti-aliasing spreads the line), none of blue.
    assert np.all(faint[:2] <= np.array(OPENING_RGB[:2]) * FAINT + 1)
    assert np.all(faint[:2] >= np.array(OPENING_RGB[:2]) * FAINT / 2) and faint[2] == 0


def test_a_run_without_media_writes_no_index(box, tmp_path):
    run_benchmark(trial_list([box], 1, 0), "low", _low_scores, tmp_path / "run")
    (row,) = read_trials(tmp_path / "run")
    assert row.media is None and not (tmp_path / "run" / "index.html").exists()


def test_the_rates_plot_s_error_bars_reach_the_wilson_bounds():
    from simgrasp.analysis.plots import interval_errors
    from simgrasp.analysis.stats import wilson_interval

    low, high = wilson_interval(7, 10)
    tallies = [
        {"success_rate": 0.7, "wilson95": [low, high], "detection_rate": None},
        {"success_rate": 1.0, "wilson95": list(wilson_interval(10, 10))},
    ]
    errors = interval_errors(tallies, "success_rate")
    assert errors.shape == (2, 2)
    assert errors[:, 0] == pytest.approx([100 * (0.7 - low), 100 * (high - 0.7)])
    assert errors[1, 1] == pytest.approx(0.0, abs=1e-9) and errors[0, 1] > 5
    assert interval_errors(tallies, "detection_rate").tolist() == [[0.0, 0.0], [0.0, 0.0]]
