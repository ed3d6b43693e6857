"""Run folders as records, in the real simulator: nothing lost, nothing mixed.

Every test runs real trials (the oracle on a 5 cm box, or the library's colorful box from the
command line in a child process that is killed or signalled for real).
"""

from __future__ import annotations

import json
import os
import resource
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import pytest

from simgrasp.analysis.record import TrialRecord
from simgrasp.analysis.report import SUMMARY_FILE, TRIALS_FILE, read_trials
from simgrasp.bench.protocol import get_protocol
from simgrasp.bench.run_folder import RUN_FILE, FolderMode, open_run_folder
from simgrasp.bench.runner import RunOrigin, run_benchmark, trial_list
from simgrasp.bench.trial import TrialConfig
from simgrasp.errors import UserError
from simgrasp.policies import make_policy
from simgrasp.sim.calibration import run_calibration
from tests.helpers import box_asset

pytestmark = pytest.mark.sim  # every test here drives MuJoCo


@pytest.fixture(scope="module")
def calibration():
    return run_calibration()


@pytest.fixture(scope="module")
def reference(tmp_path_factory, calibration):
    """An uninterrupted 3-trial oracle run on a box: the rows every recovery must equal."""
    folder = tmp_path_factory.mktemp("reference")
    box = box_asset(folder)
    specs = trial_list([box], trials=3, run_seed=0)
    run_benchmark(specs, "oracle", make_policy("oracle"), folder / "run", calibration=calibration)
    return box, specs, _without_timings(read_trials(folder / "run"))


def _without_timings(records) -> list[dict]:
    return [{k: v for k, v in r.to_json().items() if k != "timings"} for r in records]


def _run(specs, run_dir, calibration, mode=FolderMode.NEW, config=TrialConfig(), **origin):
    return run_benchmark(
        specs,
        "oracle",
        make_policy("oracle"),
        run_dir,
        config,
        mode=mode,
        calibration=calibration,
        origin=RunOrigin(**origin),
    )


def test_a_folder_with_rows_is_refused_and_its_rows_stay(reference, tmp_path, calibration):
    _, specs, _ = reference
    _run(specs, tmp_path / "run", calibration)
    before = (tmp_path / "run" / TRIALS_FILE).read_bytes()
    with pytest.raises(
        UserError,
        match="already holds 3 trial rows; continue that run with "
        "--resume, replace its rows with --overwrite, or choose another --out",
    ):
        _run(specs[:1], tmp_path / "run", calibration)
    assert (tmp_path / "run" / TRIALS_FILE).read_bytes() == before
    # --overwrite is the one way to replace them.
    _run(specs[:1], tmp_path / "run", calibration, mode=FolderMode.OVERWRITE)
    assert len(read_trials(tmp_path / "run")) == 1


def test_run_json_records_what_changes_the_rows(reference, tmp_path, calibration):
    box, specs, _ = reference
    _run(specs, tmp_path / "run", calibration, seed=0)
    record = json.loads((tmp_path / "run" / RUN_FILE).read_text())
    inputs = record["inputs"]
    assert inputs["seed"] == 0 and inputs["policy"]["name"] == "oracle"
    assert inputs["trials"] == [[box.name, s.trial, s.seed] for s in specs]
    assert (
        inputs["objects"][0]["name"] == box.name
        and len(inputs["objects"][0]["visual_sha256"]) == 64
    )
    assert inputs["config"]["execution"]["hold_s"] == TrialConfig().execution.hold_s
    assert record["provenance"]["packages"]["mujoco"]


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ("seed", "seed: 0 recorded, 3 asked for"),
        ("trials", "trials per object: 3 recorded, 2 asked for"),
        ("protocol", 'config.protocol.name: "paper" recorded, "ideal" asked for'),
        ("hold", "config.execution.hold_s: 1.0 recorded, 2.0 asked for"),
        ("object", "objects: other mesh or properties for test_box"),
        ("policy", "policy.name"),
    ],
)
def test_resume_refuses_other_inputs_naming_the_field(
    reference, tmp_path, calibration, change, field
):
    box, specs, _ = reference
    _run(specs, tmp_path / "run", calibration, seed=0)
    config, seed, policy = TrialConfig(), 0, "oracle"
    if change == "seed":
        specs, seed = trial_list([box], 3, 3), 3
    elif change == "trials":
        specs = specs[:2]
    elif change == "protocol":
        config = TrialConfig(protocol=get_protocol("ideal"))
    elif change == "hold":
        config = TrialConfig(execution=replace(config.execution, hold_s=2.0))
    elif change == "object":
        heavier = replace(box, mass_kg=0.3)
        specs = trial_list([heavier], 3, 0)
    elif change == "policy":
        policy = "pca"
    with pytest.raises(UserError, match="--resume: this command differs") as error:
        run_benchmark(
            specs,
            policy,
            make_policy(policy),
            tmp_path / "run",
            config,
            mode=FolderMode.RESUME,
            calibration=calibration,
            origin=RunOrigin(seed=seed),
        )
    assert field in str(error.value)
    assert len(read_trials(tmp_path / "run")) == 3


def test_resume_with_more_trials_extends_the_run_to_the_rows_of_a_longer_one(
    reference, tmp_path, calibration
):
    _, specs, rows = reference
    run_dir = tmp_path / "run"
    _run(specs[:2], run_dir, calibration)
    kept = (run_dir / TRIALS_FILE).read_bytes()
    summary = _run(specs, run_dir, calibration, mode=FolderMode.RESUME)
    assert (run_dir / TRIALS_FILE).read_bytes().startswith(kept)  # two kept, one run
    assert _without_timings(read_trials(run_dir)) == rows
    assert summary["overall"]["trials"] == 3
    inputs = json.loads((run_dir / RUN_FILE).read_text())["inputs"]
    assert len(inputs["trials"]) == 3
    # The longer list is now the run's: the shorter one no longer resumes it.
    with pytest.raises(UserError, match="trials per object: 3 recorded, 2 asked for"):
        _run(specs[:2], run_dir, calibration, mode=FolderMode.RESUME)


def test_a_second_writer_is_refused_while_the_first_holds_the_folder(reference, tmp_path):
    _, specs, _ = reference
    with open_run_folder(tmp_path / "run", {"x": 1}, FolderMode.NEW, "hint"):
        with pytest.raises(UserError, match=rf"being written by process {os.getpid()}"):
            with open_run_folder(tmp_path / "run", {"x": 1}, FolderMode.RESUME, "hint"):
                pass
        assert (tmp_path / "run" / ".lock").is_file()
    # Released when the first one closes, and its lock file removed: the run ended normally.
    assert not (tmp_path / "run" / ".lock").exists()
    with open_run_folder(tmp_path / "run", {"x": 1}, FolderMode.RESUME, "hint"):
        pass
    # A writer that fails midway keeps the lock file (released by the kernel all the same).
    with pytest.raises(RuntimeError):
        with open_run_folder(tmp_path / "run", {"x": 1}, FolderMode.RESUME, "hint"):
            raise RuntimeError("midway")
    assert (tmp_path / "run" / ".lock").is_file()
    with open_run_folder(tmp_path / "run", {"x": 1}, FolderMode.RESUME, "hint"):
        pass


def test_a_torn_last_line_is_dropped_on_resume_and_the_rows_equal_an_uninterrupted_run(
    reference, tmp_path, calibration, capsys
):
    _, specs, rows = reference
    run_dir = tmp_path / "run"
    _run(specs, run_dir, calibration)
    lines = (run_dir / TRIALS_FILE).read_bytes().splitlines(keepends=True)
    (run_dir / TRIALS_FILE).write_bytes(lines[0] + lines[1][: len(lines[1]) // 2])
    assert _without_timings(read_trials(run_dir)) == rows[:1]  # as --resume: not counted
    assert "torn last line" in capsys.readouterr().err
    summary = _run(specs, run_dir, calibration, mode=FolderMode.RESUME)
    assert "dropped a torn last line" in capsys.readouterr().err
    assert _without_timings(read_trials(run_dir)) == rows
    assert summary["overall"]["trials"] == 3


def test_progress_after_a_resume_counts_the_kept_rows(reference, tmp_path, calibration):
    _, specs, rows = reference
    run_dir = tmp_path / "run"
    _run(specs, run_dir, calibration)
    first = (run_dir / TRIALS_FILE).read_text().splitlines()[0]
    (run_dir / TRIALS_FILE).write_text(first + "\n")
    seen = []
    run_benchmark(
        specs,
        "oracle",
        make_policy("oracle"),
        run_dir,
        mode=FolderMode.RESUME,
        calibration=calibration,
        progress=seen.append,
    )
    assert [(p.done, p.total) for p in seen] == [(2, 3), (3, 3)]
    assert [p.successes for p in seen] == [
        sum(r["success"] for r in rows[:2]),
        sum(r["success"] for r in rows),
    ]


def test_a_damaged_line_before_the_last_is_an_error_naming_it(reference, tmp_path, calibration):
    _, specs, _ = reference
    run_dir = tmp_path / "run"
    _run(specs, run_dir, calibration)
    lines = (run_dir / TRIALS_FILE).read_text().splitlines()
    lines[1] = lines[1][:40]
    (run_dir / TRIALS_FILE).write_text("\n".join(lines) + "\n")
    with pytest.raises(UserError, match=r"trials.jsonl:2: not a trial row.*delete that line"):
        _run(specs, run_dir, calibration, mode=FolderMode.RESUME)


def test_report_refuses_duplicate_trials(reference, tmp_path, calibration):
    _, specs, _ = reference
    run_dir = tmp_path / "run"
    _run(specs, run_dir, calibration)
    rows = (run_dir / TRIALS_FILE).read_text()
    (run_dir / TRIALS_FILE).write_text(rows + rows.splitlines()[0] + "\n")
    with pytest.raises(UserError, match=r"same trial more than once \(test_box #0\)"):
        read_trials(run_dir)


def test_a_failed_write_leaves_no_torn_row_and_says_how_to_resume(reference, tmp_path, calibration):
    # A real failed write(2): the kernel refuses to grow the file past RLIMIT_FSIZE (EFBIG),
    # the same path as a full disk (ENOSPC).
    _, specs, rows = reference
    run_dir = tmp_path / "run"
    _run(specs, run_dir, calibration)  # a real first row, to size the limit by
    first = (run_dir / TRIALS_FILE).read_bytes().splitlines(keepends=True)[0]
    records = [TrialRecord.from_json(row) for row in rows]
    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    previous = signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    with open_run_folder(run_dir, {"any": 1}, FolderMode.OVERWRITE, "RESUME-HINT") as folder:
        folder.append(records[0])
        resource.setrlimit(resource.RLIMIT_FSIZE, (len(first) + 100, hard))
        try:
            with pytest.raises(
                UserError,
                match=r"cannot write .*trials.jsonl.*1 trials done "
                r"are kept; make room, then continue with: RESUME-HINT",
            ):
                folder.append(records[1])
        finally:
            resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))
            signal.signal(signal.SIGXFSZ, previous)
    assert [json.loads(line) for line in (run_dir / TRIALS_FILE).read_text().splitlines()] == [
        records[0].to_json()
    ]


# --- the command line, in child processes that are killed or signalled ---------------------

_COMMAND = ["--objects", "colorful_box", "--trials", "3", "--policy", "oracle", "--quiet"]


def _simgrasp(*args: str) -> list[str]:
    return [sys.executable, "-m", "simgrasp.cli.main", *args]


#: The command without --quiet: the child prints one progress line per finished trial.
_TALKING = [a for a in _COMMAND if a != "--quiet"]


def _wait_for_progress(process: subprocess.Popen, count: int) -> list[str]:
    """Read the child's standard error until its progress line of trial ``count`` (printed
    as the trial finishes, just before its row is appended) and return the lines read; no
    deadline: it waits on the child's own output, and fails if the child ends first."""
    assert process.stderr is not None
    lines = []
    for line in process.stderr:  # blocks until the child writes a line or closes the pipe
        lines.append(line)
        if line.startswith(f"[{count:>4}/"):
            return lines
    raise AssertionError(f"the run ended (exit {process.wait()}) before trial {count}: {lines}")


def _wait_for_rows(run_dir: Path, count: int, process: subprocess.Popen) -> list[str]:
    """:func:`_wait_for_progress`, then until trials.jsonl holds those ``count`` rows (the
    child appends a trial's row just after printing its line; no deadline either)."""
    lines = _wait_for_progress(process, count)
    path = run_dir / TRIALS_FILE
    while not (path.is_file() and path.read_bytes().count(b"\n") >= count):
        assert process.poll() is None, f"the run ended before writing {count} rows"
        time.sleep(0.01)
    return lines


@pytest.fixture(scope="module")
def cli_reference(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("cli") / "run"
    subprocess.run(_simgrasp("run", *_COMMAND, "--out", str(run_dir)), check=True)
    return _without_timings(read_trials(run_dir))


@pytest.mark.slow
@pytest.mark.parametrize("rows_before_kill", [0, 1, 2])
def test_kill_9_then_resume_equals_an_uninterrupted_run(cli_reference, tmp_path, rows_before_kill):
    run_dir = tmp_path / "run"
    process = subprocess.Popen(
        _simgrasp("run", *_TALKING, "--out", str(run_dir)), stderr=subprocess.PIPE, text=True
    )
    if rows_before_kill:
        _wait_for_rows(run_dir, rows_before_kill, process)
    else:  # as soon as the folder exists (or the child has ended): polled, no deadline
        while not (run_dir / RUN_FILE).is_file() and process.poll() is None:
            time.sleep(0.05)
    process.kill()
    process.communicate()
    # A second run without --resume is refused; with it, the rows equal the reference.
    if (run_dir / TRIALS_FILE).is_file() and (run_dir / TRIALS_FILE).stat().st_size:
        refused = subprocess.run(
            _simgrasp("run", *_COMMAND, "--out", str(run_dir)), capture_output=True, text=True
        )
        assert refused.returncode == 2 and "--resume" in refused.stderr
    subprocess.run(_simgrasp("run", *_COMMAND, "--out", str(run_dir), "--resume"), check=True)
    assert _without_timings(read_trials(run_dir)) == cli_reference


@pytest.mark.slow
def test_sigterm_ends_after_the_trial_writes_the_report_and_prints_the_resume_command(
    cli_reference, tmp_path
):
    run_dir = tmp_path / "run"
    command = [*_COMMAND[:3], "8", *_COMMAND[4:]]  # 8 trials: still running when signalled
    command = [a for a in command if a != "--quiet"]
    process = subprocess.Popen(
        _simgrasp("run", *command, "--out", str(run_dir)), stderr=subprocess.PIPE, text=True
    )
    before = "".join(_wait_for_rows(run_dir, 1, process))
    # A second writer is refused at once while the first holds the folder, naming it.
    with pytest.raises(UserError, match=f"being written by process {process.pid}"):
        with open_run_folder(run_dir, {}, FolderMode.RESUME, "hint"):
            pass
    process.send_signal(signal.SIGTERM)
    _, rest = process.communicate()  # until the child ends: no deadline
    stderr = before + rest
    assert process.returncode == 143, stderr
    assert "stopped by SIGTERM" in stderr
    resume = stderr.strip().splitlines()[-1].split("continue with: ", 1)[1]
    done = json.loads((run_dir / SUMMARY_FILE).read_text())["overall"]["trials"]
    assert 1 <= done < 8 and len(read_trials(run_dir)) == done
    # The printed command continues the run to the end.
    assert resume.startswith("simgrasp run ") and resume.endswith(" --resume")
    python_command = resume.replace("simgrasp ", f"{sys.executable} -m simgrasp.cli.main ", 1)
    subprocess.run(python_command, shell=True, check=True)
    rows = _without_timings(read_trials(run_dir))
    assert len(rows) == 8 and rows[:3] == cli_reference


@pytest.mark.parametrize(
    ("command", "kind"),
    [
        (["run", *_COMMAND], "file"),
        (["run", *_COMMAND], "under_a_file"),
        (["run", *_COMMAND], "proc"),
        (["dataset", "--images", "1"], "under_a_file"),
        (["cv", "--data", "x"], "proc"),
    ],
)
def test_unwritable_outputs_are_one_line_errors_before_any_work(tmp_path, command, kind):
    (tmp_path / "a_file").write_text("x")
    out = {
        "file": tmp_path / "a_file",
        "under_a_file": tmp_path / "a_file" / "run",
        "proc": Path("/proc/simgrasp-test"),
    }[kind]
    result = subprocess.run(_simgrasp(*command, "--out", str(out)), capture_output=True, text=True)
    assert result.returncode == 2, result.stderr
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr
    assert "--out" in result.stderr
