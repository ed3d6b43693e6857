"""The grasp-candidate cache returns exactly what a fresh computation does, never a stale or
damaged entry, and can be turned off."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import trimesh

from simgrasp.groundtruth import candidate_cache
from simgrasp.groundtruth.candidate_cache import (
    CACHE_ENV,
    cached_object_grasp_candidates,
    candidates_key,
    default_cache_dir,
)
from simgrasp.groundtruth.grasp_labels import LabelConfig, object_grasp_candidates
from tests.helpers import box_asset

LABELS = LabelConfig(n_samples=200)


@pytest.fixture
def mesh_path(tmp_path):
    return box_asset(tmp_path, size_m=(0.08, 0.04, 0.03)).visual_mesh


def _assert_same(a, b) -> None:
    for name, value in dataclasses.asdict(a).items():
        np.testing.assert_array_equal(value, getattr(b, name), err_msg=name)


def _entries(cache):
    return sorted((cache / "grasp_candidates").glob("*.npz"))


def test_cached_candidates_equal_a_fresh_computation(mesh_path, tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    fresh = object_grasp_candidates(
        trimesh.load(str(mesh_path), force="mesh"), np.random.default_rng(5), LABELS
    )
    first = cached_object_grasp_candidates(mesh_path, 5, LABELS, cache)
    _assert_same(first, fresh)
    assert len(_entries(cache)) == 1 and len(fresh.width_m) > 10

    def no_recomputing(*args, **kwargs):
        raise AssertionError("the cache entry was not used")

    monkeypatch.setattr(candidate_cache, "object_grasp_candidates", no_recomputing)
    _assert_same(cached_object_grasp_candidates(mesh_path, 5, LABELS, cache), fresh)


def test_other_inputs_are_other_entries(mesh_path, tmp_path):
    base = candidates_key(mesh_path, 5, LABELS)
    assert candidates_key(mesh_path, 6, LABELS) != base
    assert candidates_key(mesh_path, 5, dataclasses.replace(LABELS, plate_m=0.03)) != base
    (tmp_path / "other").mkdir()
    other_mesh = box_asset(tmp_path / "other", size_m=(0.08, 0.04, 0.031)).visual_mesh
    assert candidates_key(other_mesh, 5, LABELS) != base
    assert candidates_key(mesh_path, 5, LABELS) == base


def test_a_damaged_entry_is_recomputed_and_rewritten(mesh_path, tmp_path):
    cache = tmp_path / "cache"
    good = cached_object_grasp_candidates(mesh_path, 5, LABELS, cache)
    (entry,) = _entries(cache)
    entry.write_bytes(b"PK\x03\x04 half a file")
    _assert_same(cached_object_grasp_candidates(mesh_path, 5, LABELS, cache), good)
    _assert_same(candidate_cache.load_candidates(entry), good)


def test_cache_directory_comes_from_the_environment(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "mine"))
    assert default_cache_dir() == tmp_path / "mine"
    monkeypatch.setenv(CACHE_ENV, "off")
    assert default_cache_dir() is None
    monkeypatch.delenv(CACHE_ENV)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert default_cache_dir() == tmp_path / "xdg" / "simgrasp"


def test_a_computation_is_announced_and_a_cache_hit_is_not(mesh_path, tmp_path):
    lines: list[str] = []
    cache = tmp_path / "cache"
    first = cached_object_grasp_candidates(mesh_path, 5, LABELS, cache, announce=lines.append)
    assert len(lines) == 2
    assert lines[0] == f"ground truth of {mesh_path.name}: computing once (cached in {cache})"
    assert lines[1].startswith(f"ground truth of {mesh_path.name}: {len(first.centre)} candidates")
    cached_object_grasp_candidates(mesh_path, 5, LABELS, cache, announce=lines.append)
    assert len(lines) == 2
