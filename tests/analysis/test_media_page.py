"""A run's media page in a real headless browser (Debian's chromium through Selenium): it
loads from disk, lists every row, its images load, and its outcome filter works."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from simgrasp.bench.runner import run_benchmark, trial_list
from simgrasp.grasp.rectangle import Detections
from simgrasp.policies import make_policy
from tests.helpers import box_asset

CHROMIUM = shutil.which("chromium")
CHROMEDRIVER = shutil.which("chromedriver")
webdriver = pytest.importorskip("selenium.webdriver")
pytestmark = [
    pytest.mark.sim,
    pytest.mark.skipif(
        CHROMIUM is None or CHROMEDRIVER is None,
        reason="needs Debian's chromium and chromium-driver (.ci/run installs them)",
    ),
]


class _EveryOtherTrialNothing:
    """pca, except that every other call answers one rectangle scoring 0.2 (no_candidate)."""

    name = "alternating"

    def __init__(self) -> None:
        self._pca = make_policy("pca")
        self._calls = 0

    def __call__(self, view, rng):
        self._calls += 1
        if self._calls % 2:
            return Detections(np.array([[160.0, 160.0, 40.0, 20.0, 0.0]]), np.array([0.2]))
        return self._pca(view, rng)


@pytest.fixture(scope="module")
def media_run(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("media")
    policy = _EveryOtherTrialNothing()
    run_dir = folder / "run"
    run_benchmark(
        trial_list([box_asset(folder)], 4, 0), policy.name, policy, run_dir, save_media=True
    )
    return run_dir


@pytest.fixture(scope="module")
def browser():
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in (
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--allow-file-access-from-files",
    ):
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    yield driver
    driver.quit()


def _visible_outcomes(driver) -> list[str]:
    return driver.execute_script(
        "return [...document.querySelectorAll('#trials tbody tr')]"
        ".filter(r => r.style.display !== 'none').map(r => r.dataset.outcome);"
    )


def test_the_page_lists_every_row_its_images_load_and_the_filter_works(media_run, browser):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select, WebDriverWait

    browser.get((media_run / "index.html").as_uri())
    rows = _visible_outcomes(browser)
    assert len(rows) == 4 and rows.count("no_candidate") == 2
    WebDriverWait(browser, 60).until(
        lambda d: d.execute_script(
            "return [...document.images].every(i => i.complete && i.naturalWidth > 0);"
        )
    )  # a wait for an event (each image decoded), not a deadline: it fails only on a hang
    sizes = browser.execute_script(
        "return [...document.images].map(i => [i.naturalWidth, i.naturalHeight]);"
    )
    assert len(sizes) == 4 and all(width == 640 for width, _ in sizes)
    select = Select(browser.find_element(By.ID, "outcome"))
    select.select_by_value("no_candidate")
    assert _visible_outcomes(browser) == ["no_candidate", "no_candidate"]
    assert browser.find_element(By.ID, "shown").text == "2"
    select.select_by_value("all")
    assert len(_visible_outcomes(browser)) == 4
    select.select_by_value("success")
    assert all(outcome == "success" for outcome in _visible_outcomes(browser))
