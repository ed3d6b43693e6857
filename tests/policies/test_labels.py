"""Policy labels: ``LABEL=SPEC`` anywhere, a policy's own name otherwise, and distinct labels
derived from paths where two policies would share one (two ``model.pt``, two factories of one
name) — printed, never an error and never a silent merge."""

from __future__ import annotations

import shutil

import pytest

from simgrasp.errors import UserError
from simgrasp.policies.registry import (
    DEFAULT_CHECKPOINT,
    make_labelled_policies,
    parse_policy_spec,
    unique_labels,
)


def test_a_label_prefix_names_any_spec():
    spec = parse_policy_spec("baseline=pca")
    assert (spec.kind, spec.target, spec.label) == ("registered", "pca", "baseline")
    spec = parse_policy_spec(f"shipped={DEFAULT_CHECKPOINT}")
    assert spec.kind == "checkpoint" and spec.label == "shipped"
    assert spec.source == DEFAULT_CHECKPOINT


def test_two_model_pt_in_different_folders_get_their_folders_names(tmp_path):
    for run in ("run_a", "run_b"):
        (tmp_path / run).mkdir()
        shutil.copy(DEFAULT_CHECKPOINT, tmp_path / run / "model.pt")
    specs = [str(tmp_path / "run_a" / "model.pt"), str(tmp_path / "run_b" / "model.pt")]
    policies, notes = make_labelled_policies(specs)
    assert [label for label, _, _ in policies] == ["run_a-model", "run_b-model"]
    assert len(notes) == 2 and "labelled run_a-model" in notes[0]
    # A label given to one of them is kept; the other keeps its own name.
    labels, notes = unique_labels([f"mine={specs[0]}", specs[1]], ["model", "model"])
    assert labels == ["mine", "model"] and notes == []


def test_two_factories_of_one_name_are_told_apart_by_their_modules(tmp_path, monkeypatch):
    for module in ("lab_one", "lab_two"):
        (tmp_path / f"{module}.py").write_text(
            "def make_policy(arg):\n    return lambda view, rng: None\n"
        )
    monkeypatch.syspath_prepend(str(tmp_path))
    policies, notes = make_labelled_policies(["lab_one:make_policy", "lab_two:make_policy"])
    assert [label for label, _, _ in policies] == ["lab_one-make_policy", "lab_two-make_policy"]
    assert [p.name for _, _, p in policies] == ["make_policy", "make_policy"]
    assert len(notes) == 2


def test_a_policy_s_own_name_is_its_label_and_the_same_spec_twice_is_numbered():
    labels, _ = unique_labels(["pca"], ["grasp-net-v2"])
    assert labels == ["grasp-net-v2"]
    labels, notes = unique_labels(["oracle", "oracle"], ["oracle", "oracle"])
    assert labels == ["oracle-1", "oracle-2"] and len(notes) == 2


def test_two_equal_given_labels_are_a_user_error():
    with pytest.raises(UserError, match="same label: x, x"):
        unique_labels(["x=oracle", "x=pca"], ["oracle", "pca"])


def test_a_module_that_cannot_be_imported_is_named_as_such():
    with pytest.raises(UserError, match="cannot import module 'nosuchmod'"):
        parse_policy_spec("nosuchmod:make")
    with pytest.raises(UserError, match="unknown policy 'nosuchmod'"):
        parse_policy_spec("nosuchmod")


@pytest.mark.sim
def test_compare_of_two_model_pt_records_each_label_spec_and_sha256(tmp_path, capsys):
    import hashlib
    import json

    from simgrasp.analysis.report import read_trials
    from simgrasp.cli.main import main

    for run in ("run_a", "run_b"):
        (tmp_path / run).mkdir()
        shutil.copy(DEFAULT_CHECKPOINT, tmp_path / run / "model.pt")
    specs = [str(tmp_path / run / "model.pt") for run in ("run_a", "run_b")]
    out = tmp_path / "cmp"
    argv = ["compare", *specs, "--objects", "banana", "--trials", "1", "--out", str(out)]
    assert main([*argv, "--quiet"]) == 0
    assert "labelled run_a-model" in capsys.readouterr().err
    sha256 = hashlib.sha256(DEFAULT_CHECKPOINT.read_bytes()).hexdigest()
    outcomes = []
    for label, spec in zip(("run_a-model", "run_b-model"), specs, strict=True):
        record = json.loads((out / label / "run.json").read_text())
        assert record["policy_spec"] == spec
        assert record["inputs"]["policy"] == {"name": label, "checkpoint_sha256": sha256}
        (row,) = read_trials(out / label)
        assert row.policy == label
        outcomes.append((row.success, row.failure, row.grasp))
    assert outcomes[0] == outcomes[1]  # the same weights on the same trial: the same row
