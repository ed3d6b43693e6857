"""Shared fixtures: a small real box in a temporary folder; the grasp-candidate cache in a
temporary folder too, so tests neither read nor fill the user's cache. Helpers that tests
import live in :mod:`tests.helpers`."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

try:  # torchvision pulls in triton, whose LLVM crashes when Mesa's (EGL rendering) loaded
    import torchvision  # noqa: F401  first; imported here, any test order is safe
except ImportError:  # the unit tier may run without torch
    pass

from simgrasp.groundtruth.candidate_cache import CACHE_ENV
from simgrasp.objects.asset import ObjectAsset
from tests.helpers import box_asset


@pytest.fixture(scope="session", autouse=True)
def candidate_cache(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("candidate_cache")
    previous = os.environ.get(CACHE_ENV)
    os.environ[CACHE_ENV] = str(folder)
    yield folder
    if previous is None:
        os.environ.pop(CACHE_ENV, None)
    else:
        os.environ[CACHE_ENV] = previous


@pytest.fixture
def box(tmp_path: Path) -> ObjectAsset:
    return box_asset(tmp_path)
