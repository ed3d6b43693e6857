"""The command line: bad input gives one line and exit code 2; a small real run works."""

from __future__ import annotations

import json
import shlex
import subprocess
import sys

import pytest
import trimesh

from simgrasp.cli.main import main


def _error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err  # one line, no traceback
    return err[0]


def test_unknown_object_lists_valid_names(capsys):
    assert main(["run", "--objects", "bananna", "--trials", "1"]) == 2
    line = _error_line(capsys)
    assert "bananna" in line and "banana" in line and "wrench" in line


@pytest.mark.parametrize("trials", ["0", "-3", "many"])
def test_bad_trial_count(capsys, trials):
    with pytest.raises(SystemExit) as exit_info:
        main(["run", "--trials", trials])
    assert exit_info.value.code == 2
    assert "--trials" in _error_line(capsys)


def test_unknown_policy_and_missing_checkpoint(capsys, tmp_path):
    assert main(["run", "--objects", "banana", "--trials", "1", "--policy", "magic"]) == 2
    line = _error_line(capsys)
    assert "oracle" in line and "pca" in line
    missing = tmp_path / "nothing.pt"
    assert main(["run", "--objects", "banana", "--trials", "1", "--policy", str(missing)]) == 2
    assert "does not exist" in _error_line(capsys)


def test_missing_and_empty_mesh_folders(capsys, tmp_path):
    assert main(["run", "--objects-dir", str(tmp_path / "nowhere"), "--trials", "1"]) == 2
    _error_line(capsys)
    assert main(["run", "--objects-dir", str(tmp_path), "--trials", "1"]) == 2
    _error_line(capsys)


def test_report_of_a_folder_without_trials(capsys, tmp_path):
    assert main(["report", str(tmp_path)]) == 2
    assert "trials.jsonl" in _error_line(capsys)


@pytest.mark.sim
def test_run_on_user_meshes_writes_the_run_folder(capsys, tmp_path):
    meshes = tmp_path / "meshes" / "blocks"
    meshes.mkdir(parents=True)
    trimesh.creation.box(extents=(0.05, 0.06, 0.05)).export(meshes / "block.stl")
    trimesh.creation.box(extents=(0.4, 0.4, 0.05)).export(meshes / "slab.stl")  # too big
    out = tmp_path / "run"
    code = main(
        [
            "run",
            "--objects-dir",
            str(tmp_path / "meshes"),
            "--trials",
            "2",
            "--out",
            str(out),
            "--policy",
            "oracle",
        ]
    )
    assert code == 0
    captured = capsys.readouterr()
    assert "slab" in captured.err  # skipped with a warning, the run goes on
    rows = [json.loads(line) for line in (out / "trials.jsonl").read_text().splitlines()]
    assert [(r["object"], r["category"], r["split"]) for r in rows] == [
        ("block", "blocks", "custom")
    ] * 2
    assert "Suc./Tr." in (out / "table.md").read_text()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["overall"]["trials"] == 2
    # run.json keeps the command line that made the folder, to run it again.
    command = json.loads((out / "run.json").read_text())["command"]
    assert command == shlex.join(
        ["simgrasp", "run", "--objects-dir", str(tmp_path / "meshes"), "--trials", "2"]
        + ["--out", str(out), "--policy", "oracle"]
    )
    # ``report`` recomputes the same summary from trials.jsonl.
    assert main(["report", str(out)]) == 0
    assert json.loads((out / "summary.json").read_text()) == summary


@pytest.mark.sim
@pytest.mark.parametrize("backend", ["bogus", "osmesa"])
def test_broken_opengl_backend_is_one_line(backend):
    import os

    env = {**os.environ, "MUJOCO_GL": backend, "PYOPENGL_PLATFORM": backend}
    done = subprocess.run(
        [sys.executable, "-m", "simgrasp.cli.main", "calibrate"],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    if done.returncode == 0:  # pragma: no cover - this machine has that backend
        pytest.skip(f"MUJOCO_GL={backend} works here")
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "MUJOCO_GL=egl" in lines[0]


def test_a_refused_run_leaves_no_folder_behind(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["run", "--objects", "banana", "--trials", "1", "--policy", "magic"]) == 2
    out = tmp_path / "never" / "made"
    assert main(["run", "--objects", "bananna", "--trials", "1", "--out", str(out)]) == 2
    capsys.readouterr()
    assert list(tmp_path.iterdir()) == []  # neither runs/<run-id> nor the --out folder


def test_top_level_help_imports_no_command_module_nor_mujoco_or_torch():
    code = (
        "import sys\n"
        "from simgrasp.cli.main import main\n"
        "try:\n    main(['--help'])\nexcept SystemExit as stop:\n    assert stop.code == 0\n"
        "heavy = [m for m in ('mujoco', 'torch', 'trimesh', 'simgrasp.cli.sim_commands') "
        "if m in sys.modules]\n"
        "assert not heavy, heavy\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    for name in ("run", "compare", "regress", "train", "dataset"):
        assert name in result.stdout


@pytest.mark.sim
def test_a_run_without_out_goes_to_runs_and_leaves_no_lock(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["run", "--objects", "banana", "--trials", "1", "--policy", "pca", "--quiet"]) == 0
    (run_dir,) = (tmp_path / "runs").iterdir()
    assert [p.name for p in tmp_path.iterdir()] == ["runs"]  # nothing under results/
    assert (run_dir / "trials.jsonl").read_text().count("\n") == 1
    assert not (run_dir / ".lock").exists()
    assert f"results: {run_dir.relative_to(tmp_path)}" in capsys.readouterr().out


def test_the_parser_s_arrangements_are_the_simulator_s():
    from simgrasp.cli.sim_commands import ARRANGEMENTS
    from simgrasp.sim.clutter import ARRANGEMENTS as SIMULATED

    assert ARRANGEMENTS == SIMULATED
