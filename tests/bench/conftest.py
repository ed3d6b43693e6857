"""Fixtures of the run tests: two small boxes to run trials on."""

from __future__ import annotations

from dataclasses import replace

import pytest

from tests.helpers import box_asset


@pytest.fixture()
def two_boxes(tmp_path):
    """Two boxes of different sizes (``box_0``, ``box_1``), meshes under ``tmp_path``."""
    boxes = []
    for i, size in enumerate([(0.05, 0.04, 0.04), (0.06, 0.035, 0.03)]):
        (tmp_path / f"box{i}").mkdir()
        boxes.append(replace(box_asset(tmp_path / f"box{i}", size, 0.1), name=f"box_{i}"))
    return boxes
