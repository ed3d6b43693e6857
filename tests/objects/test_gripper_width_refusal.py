"""The gripper-width rule for users' meshes at its edge: a mesh whose narrower horizontal
side is just inside the gripper's opening is kept, one just wider is refused, saying so."""

from __future__ import annotations

import pytest
import trimesh

from simgrasp.errors import UserError
from simgrasp.objects.user_meshes import MeshPreparation, load_objects_dir

#: The box's sides [m]: 6 cm is the narrower horizontal side, the one a grasp spans.
BOX_M = (0.09, 0.06, 0.04)
NARROW_M = 0.06


@pytest.fixture()
def box_dir(tmp_path):
    folder = tmp_path / "meshes"
    folder.mkdir()
    trimesh.creation.box(BOX_M).export(folder / "block.stl")
    return folder


def test_a_mesh_just_inside_the_opening_is_kept(box_dir, tmp_path):
    preparation = MeshPreparation(max_opening_m=NARROW_M + 1e-4)
    assets, _ = load_objects_dir(box_dir, cache_dir=tmp_path / "cache", preparation=preparation)
    assert [a.name for a in assets] == ["block"]


def test_a_mesh_just_wider_than_the_opening_is_refused_with_its_width(box_dir, tmp_path):
    preparation = MeshPreparation(max_opening_m=NARROW_M - 1e-4)
    with pytest.raises(UserError) as refused:
        load_objects_dir(box_dir, cache_dir=tmp_path / "cache", preparation=preparation)
    message = str(refused.value)
    assert "block.stl: skipped, too big for the gripper" in message
    assert "its narrower horizontal side is 6.0 cm" in message
