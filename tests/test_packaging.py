"""A regular (non-editable) install carries the shipped folders: the wheel holds them."""

from __future__ import annotations

import json
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from simgrasp.resources import CHECKOUT_ROOT, SHIPPED_FOLDERS, shipped_dir

REPO = Path(__file__).resolve().parents[1]


def test_shipped_folders_are_found_in_the_checkout():
    for name in SHIPPED_FOLDERS:
        assert shipped_dir(name) == CHECKOUT_ROOT / name
    with pytest.raises(ValueError, match="not one of the shipped folders"):
        shipped_dir("data")


@pytest.mark.slow
def test_the_wheel_carries_scenes_assets_policies_and_baselines(tmp_path):
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            str(REPO),
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(tmp_path),
        ],
        check=True,
        capture_output=True,
    )
    (wheel,) = tmp_path.glob("simgrasp-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    shipped = "simgrasp/_shipped/"
    manifest = json.loads((REPO / "assets" / "objects" / "manifest.json").read_text())
    expected = {f"{shipped}assets/objects/manifest.json"}
    for record in manifest["objects"]:
        for file in [record["visual_mesh"], *record["collision_meshes"]]:
            expected.add(f"{shipped}assets/objects/{file}")
    expected |= {f"{shipped}scenes/{p.name}" for p in (REPO / "scenes").glob("*.xml")}
    expected |= {f"{shipped}policies/default.pt", f"{shipped}policies/default.md"}
    baselines = REPO / "results/baselines"
    expected |= {
        f"{shipped}results/baselines/{p.relative_to(baselines).as_posix()}"
        for p in baselines.rglob("*.json")
    }
    assert f"{shipped}results/baselines/clutter/pile.json" in expected
    assert expected - names == set()
    assert "simgrasp/resources.py" in names and "simgrasp/bench/runner.py" in names
