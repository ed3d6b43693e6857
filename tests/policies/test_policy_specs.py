"""Any policy can enter: specs, entry points, checkpoint dispatch by stored model type, the
6-DoF path, and a View without ground truth; each run for real where a trial runs."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

import simgrasp
from simgrasp.errors import UserError
from simgrasp.grasp.outcome import Failure
from simgrasp.policies.learned import LearnedPolicy
from simgrasp.policies.registry import (
    DEFAULT_CHECKPOINT,
    ENTRY_POINT_GROUP,
    make_policy,
    parse_policy_spec,
)

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "topdown_policy"


@pytest.fixture()
def example_on_path(monkeypatch):
    """The example package importable (as ``pip install -e`` would make it)."""
    monkeypatch.syspath_prepend(str(EXAMPLES))
    yield
    sys.modules.pop("topdown_policy", None)


@pytest.fixture()
def example_installed(tmp_path, monkeypatch, example_on_path):
    """The example's entry point visible to importlib.metadata, as an installed
    distribution's ``entry_points.txt`` makes it (what ``pip install`` writes)."""
    dist = tmp_path / "site" / "simgrasp_topdown_policy-0.1.0.dist-info"
    dist.mkdir(parents=True)
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: simgrasp-topdown-policy\n")
    (dist / "entry_points.txt").write_text(
        f"[{ENTRY_POINT_GROUP}]\ntopdown = topdown_policy:make_policy\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path / "site"))


def test_spec_forms_parse_to_their_kinds(tmp_path, example_on_path):
    assert parse_policy_spec("pca").kind == "registered"
    assert parse_policy_spec(str(DEFAULT_CHECKPOINT)).kind == "checkpoint"
    module = parse_policy_spec("topdown_policy:make_policy:0.02")
    assert (module.kind, module.target, module.arg) == (
        "module",
        "topdown_policy:make_policy",
        "0.02",
    )
    assert module.label == "make_policy-0"  # the argument's stem appended
    weights = tmp_path / "small.pt"
    weights.write_bytes(b"x")
    spec = parse_policy_spec(f"topdown_policy:make_policy:{weights}")
    assert spec.source == weights  # an argument naming a file is hashed into run.json


def test_an_unknown_spec_lists_the_names_and_the_forms():
    with pytest.raises(UserError) as error:
        make_policy("nonesuch")
    message = str(error.value)
    assert "\n" not in message
    assert "unknown policy 'nonesuch'; valid: oracle, pca" in message
    assert "NAME[:ARG], a checkpoint file, or package.module:factory[:ARG]" in message
    with pytest.raises(UserError, match="policy pca takes no argument"):
        make_policy("pca:3")
    with pytest.raises(UserError, match="cannot load its factory"):
        make_policy("simgrasp.policies.pca:no_such_factory")


def test_a_checkpoint_is_dispatched_by_the_model_type_it_stores(tmp_path):
    renamed = tmp_path / "weights.bin"  # no .pt suffix: the stored type decides
    shutil.copy(DEFAULT_CHECKPOINT, renamed)
    policy = make_policy(str(renamed))
    assert isinstance(policy, LearnedPolicy) and policy.name == "weights"
    foreign = tmp_path / "other.pt"
    torch.save({"format": "someone-elses-net", "model": {}}, foreign)
    with pytest.raises(UserError, match="unknown checkpoint model type 'someone-elses-net'"):
        make_policy(str(foreign))
    untyped = tmp_path / "untyped.pt"
    torch.save({"model": {}}, untyped)
    with pytest.raises(UserError, match="stores no model type"):
        make_policy(str(untyped))


@pytest.mark.sim
def test_a_6dof_policy_from_another_package_grasps_a_box_by_module_and_by_entry_point(
    box, tmp_path, example_installed
):
    bench = simgrasp.Benchmark(objects=[box], trials=2, seed=0)
    # Both name the same policy object, whose own name ("topdown") labels its rows.
    for spec, folder in (("topdown_policy:make_policy", "by_module"), ("topdown", "by_entry")):
        result = bench.run(spec, tmp_path / folder)
        assert all(r.grasp_kind == "pose" for r in result.rows)
        assert result.successes == 2, [r.failure for r in result.rows]
        assert all(r.grasp is not None and r.detection_ok is not None for r in result.rows)
        assert result.rows[0].policy == "topdown"


def _peeks_at_ground_truth(view, rng):
    return simgrasp.Detections(view.ground_truth[:1], np.ones(1))


@pytest.mark.sim
def test_a_view_carries_no_ground_truth_and_only_a_privileged_policy_gets_it(box, tmp_path):
    bench = simgrasp.Benchmark(objects=[box], trials=1)
    cheat = simgrasp.NamedPolicy("cheat", _peeks_at_ground_truth)
    (row,) = bench.run(cheat, tmp_path / "cheat").rows
    assert row.failure is Failure.POLICY_ERROR and "ground_truth" in row.error
    assert row.privileged is None
    oracle = bench.run("oracle", tmp_path / "oracle")
    assert oracle.rows[0].privileged is True and oracle.rows[0].success
    assert oracle.summary["privileged_policies"] == ["oracle"]
    table = (tmp_path / "oracle" / "table.md").read_text()
    assert table.startswith("PRIVILEGED policy oracle (reads ground truth)")


def test_grasp_poses_project_to_the_rectangle_of_their_jaw(tmp_path):
    from simgrasp.camera_model import CameraIntrinsics
    from simgrasp.grasp.lifting import pose_rectangles

    intrinsics = CameraIntrinsics(width=320, height=320, fx=400.0, fy=400.0, cx=160.0, cy=160.0)
    # 0.5 m ahead, jaw along the camera's x axis, 8 cm open: 64 px wide, level in the image
    (rect,) = pose_rectangles(
        np.array([[0.0, 0.0, 0.5]]), np.array([[1.0, 0.0, 0.0]]), [0.08], intrinsics, 0.02
    )
    np.testing.assert_allclose(rect, [160.0, 160.0, 64.0, 16.0, 0.0], atol=1e-9)
    # jaw along the image's y (down) axis: theta -90 (the 180-degree symmetry's end)
    (rect,) = pose_rectangles(
        np.array([[0.05, 0.0, 0.5]]), np.array([[0.0, 1.0, 0.0]]), [0.08], intrinsics, 0.02
    )
    np.testing.assert_allclose(rect, [200.0, 160.0, 64.0, 16.0, -90.0], atol=1e-9)
