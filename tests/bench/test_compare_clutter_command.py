"""``simgrasp compare --protocol clutter`` on the real simulator: every policy faces the same
scene (its objects and what came to rest before the first attempt), and the comparison is
paired by scene."""

from __future__ import annotations

import json

import pytest

from simgrasp.cli.main import main

pytestmark = pytest.mark.sim


def test_two_policies_clear_the_same_scene(tmp_path, capsys):
    out = tmp_path / "cmp"
    argv = ["compare", "pca", "corner=tests.corner_policy:make_policy", "--protocol", "clutter"]
    argv += ["--objects", "fruits", "--trials", "1", "--out", str(out), "--quiet"]
    assert main(argv) == 0
    comparison = json.loads((out / "compare.json").read_text())
    assert comparison["scenes"] == 1 and set(comparison["policies"]) == {"pca", "corner"}
    first_rows = {
        label: json.loads((out / label / "trials.jsonl").read_text().splitlines()[0])
        for label in ("pca", "corner")
    }
    scenes = [rows["scene"] for rows in first_rows.values()]
    assert scenes[0]["objects"] == scenes[1]["objects"]
    assert scenes[0]["on_table"] == scenes[1]["on_table"]
    assert first_rows["pca"]["seed"] == first_rows["corner"]["seed"]
    corner = comparison["policies"]["corner"]
    assert corner["successes"] == 0 and corner["attempts"] == 2  # two failures in a row
    captured = capsys.readouterr()
    assert "paired by scene" in captured.out
    assert f"corner (1 scene) -> {out / 'corner'}" in captured.err
