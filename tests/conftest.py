"""Shared fixtures: small real objects written to a temporary folder; the grasp-candidate
cache in a temporary folder too, so tests neither read nor fill the user's cache."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
import trimesh

from simgrasp.sim.candidate_cache import CACHE_ENV
from simgrasp.sim.objects.asset import ObjectAsset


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


def box_asset(folder: Path, size_m=(0.05, 0.05, 0.05), mass_kg: float = 0.2) -> ObjectAsset:
    """A box resting on its face, in the object-frame convention (footprint centred, z >= 0)."""
    mesh = trimesh.creation.box(extents=size_m)
    mesh.apply_translation([0.0, 0.0, size_m[2] / 2])
    path = folder / "box.obj"
    mesh.export(path)
    return ObjectAsset(
        name="test_box",
        category="containers",
        split="custom",
        mass_kg=mass_kg,
        friction=0.8,
        visual_mesh=path,
        collision_meshes=(path,),
        size_m=tuple(float(s) for s in size_m),
        rgba=(0.8, 0.3, 0.2, 1.0),
    )


@pytest.fixture
def box(tmp_path: Path) -> ObjectAsset:
    return box_asset(tmp_path)
