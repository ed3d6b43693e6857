"""Outside policies in real child processes, on real trials: a policy that exits, crashes,
hangs or raises costs its own trial and nothing else; one that walks the stack finds no
ground truth; a factory that raises is one line and exit 2."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from simgrasp.analysis.report import read_trials
from simgrasp.bench.run_folder import RUN_FILE
from simgrasp.bench.runner import run_benchmark, trial_list
from simgrasp.camera_model import CameraIntrinsics
from simgrasp.errors import UserError
from simgrasp.grasp.outcome import Failure
from simgrasp.policies.base import View
from simgrasp.policies.isolation import IsolatedPolicy, PolicyFault, PolicyLimits
from simgrasp.policies.registry import build_policy, make_policy
from simgrasp.sim.calibration import run_calibration
from tests import misbehaving_policies
from tests.helpers import run_cli

pytestmark = pytest.mark.sim  # real trials in MuJoCo, real child processes

#: A short limit, so the endless policy costs its trial two seconds.
LIMITS = PolicyLimits(call_timeout_s=2.0)


@pytest.fixture(scope="module")
def calibration():
    return run_calibration()


def _spec(factory: str, tmp_path) -> str:
    return f"tests.misbehaving_policies:{factory}:{tmp_path / 'calls'}"


@pytest.mark.parametrize("workers", [1, 2])
@pytest.mark.parametrize(
    ("factory", "failure", "exit_status", "error"),
    [
        ("exit_zero", Failure.POLICY_CRASHED, 0, "ended during the call (exit status 0)"),
        ("sys_exit", Failure.POLICY_CRASHED, 3, "ended during the call (exit status 3)"),
        (
            "segfault",
            Failure.POLICY_CRASHED,
            -signal.SIGSEGV,
            "ended during the call (signal SIGSEGV (11))",
        ),
        ("sleep_forever", Failure.POLICY_TIMEOUT, None, "took longer than 2 s (--policy-timeout)"),
        ("raise_error", Failure.POLICY_ERROR, None, "RuntimeError: this policy fails on purpose"),
    ],
)
def test_a_misbehaving_policy_costs_only_its_trial(
    box, tmp_path, calibration, workers, factory, failure, exit_status, error
):
    # The policy misbehaves on its first call (trial 0); the run restarts its process and
    # trial 1 gets the policy's ordinary answer (no grasp).
    assert misbehaving_policies.BAD_CALL == 1
    spec = _spec(factory, tmp_path)
    policy = make_policy(spec, LIMITS)
    assert isinstance(policy, IsolatedPolicy) and policy.name == factory
    try:
        summary = run_benchmark(
            trial_list([box], 2, 0), factory, policy, tmp_path / "run",
            calibration=calibration, workers=workers, policy_spec=spec,
        )  # fmt: skip
    finally:
        policy.close()
    rows = read_trials(tmp_path / "run")
    assert [(r.trial, r.failure) for r in rows] == [(0, failure), (1, Failure.NO_CANDIDATE)]
    assert error in (rows[0].error or "")
    assert rows[0].policy_exit_status == exit_status
    assert rows[1].error is None and rows[1].policy_exit_status is None
    assert summary["overall"]["trials"] == 2
    record = json.loads((tmp_path / "run" / RUN_FILE).read_text())
    assert record["policy_process"] == {
        "process": "child", "call_timeout_s": 2.0, "start_timeout_s": 300.0,
    }  # fmt: skip


def test_the_command_line_run_ends_with_exit_0_and_every_row(capsys, tmp_path):
    # os._exit(0) in the trial's own process once ended the run with exit 0 and no rows.
    out = tmp_path / "run"
    code, stdout, stderr = run_cli(
        capsys, "run", "--objects", "banana", "--trials", "2", "--quiet", "--out", out,
        "--policy", _spec("exit_zero", tmp_path), "--policy-timeout", "30",
    )  # fmt: skip
    assert code == 0, stderr
    rows = read_trials(out)
    assert [r.failure for r in rows] == [Failure.POLICY_CRASHED, Failure.NO_CANDIDATE]
    assert "policy_crashed 1" in stdout
    assert json.loads((out / RUN_FILE).read_text())["policy_process"]["call_timeout_s"] == 30.0


@pytest.mark.parametrize("workers", ["1", "2"])
def test_a_factory_that_raises_is_one_line_and_exit_2(capsys, tmp_path, workers):
    out = tmp_path / "run"
    code, _, stderr = run_cli(
        capsys, "run", "--objects", "banana", "--trials", "1", "--workers", workers,
        "--out", out, "--policy", "tests.misbehaving_policies:raising_factory",
    )  # fmt: skip
    assert code == 2
    lines = stderr.strip().splitlines()
    assert lines == [
        "simgrasp run: error: policy 'tests.misbehaving_policies:raising_factory': its factory "
        "raised RuntimeError: no weights here"
    ]
    assert not out.exists()


def test_an_outside_policy_may_not_declare_itself_privileged():
    with pytest.raises(UserError, match="declares privileged = True: only simgrasp's own"):
        make_policy("tests.misbehaving_policies:privileged_outside")


def test_simgrasp_own_policies_stay_in_the_run_process():
    assert not isinstance(make_policy("pca"), IsolatedPolicy)
    assert not isinstance(make_policy("oracle"), IsolatedPolicy)
    assert isinstance(make_policy("simgrasp.policies.pca:make_pca_policy"), IsolatedPolicy)


def test_a_policy_walking_the_stack_finds_no_ground_truth(box, tmp_path, calibration):
    specs = trial_list([box], 1, 0)
    # In the trial's own process (the policy object as the API would run it) the walk
    # reaches the trial's gt_rects and grasps the box: the walk itself works.
    inside = build_policy("tests.misbehaving_policies:stack_walker")
    run_benchmark(specs, "walker", inside, tmp_path / "inside", calibration=calibration)
    [cheat] = read_trials(tmp_path / "inside")
    assert cheat.detection_ok is True and cheat.score == 1.0
    # In its child process there is no trial on the stack: no rectangle at all, so the
    # trial scores no better than one with a random rectangle (it scores nothing).
    with make_policy("tests.misbehaving_policies:stack_walker") as outside:
        run_benchmark(specs, "walker", outside, tmp_path / "outside", calibration=calibration)
    [honest] = read_trials(tmp_path / "outside")
    assert honest.failure is Failure.NO_CANDIDATE and not honest.success
    assert honest.detection_ok is None


#: A small view for the calls made without a trial.
VIEW = View(
    np.zeros((8, 8, 3), np.uint8),
    np.ones((8, 8), np.float32),
    CameraIntrinsics(8, 8, 10.0, 10.0, 4.0, 4.0),
)


def test_a_killed_policy_process_costs_its_call_and_is_restarted():
    view = VIEW
    with make_policy("tests.misbehaving_policies:random_rectangle", LIMITS) as policy:
        first = policy(view, np.random.default_rng(0))
        os.kill(policy._child.process.pid, signal.SIGKILL)  # noqa: SLF001 - kill its child
        with pytest.raises(PolicyFault) as fault:
            policy(view, np.random.default_rng(0))
        assert fault.value.failure is Failure.POLICY_CRASHED
        assert fault.value.exit_status == -signal.SIGKILL
        again = policy(view, np.random.default_rng(0))  # a fresh process, the same answer
    assert np.array_equal(first.rects, again.rects)
    in_process = build_policy("tests.misbehaving_policies:random_rectangle")
    assert np.array_equal(in_process(view, np.random.default_rng(0)).rects, first.rects)


def test_half_a_reply_cannot_block_the_run():
    with make_policy("tests.misbehaving_policies:half_reply", LIMITS) as policy:
        with pytest.raises(PolicyFault) as fault:
            policy(VIEW, np.random.default_rng(0))
    assert fault.value.failure is Failure.POLICY_TIMEOUT


def test_a_pickle_sent_by_the_policy_is_never_loaded(tmp_path):
    target = tmp_path / "pwned"
    with make_policy(f"tests.misbehaving_policies:pickle_reply:{target}", LIMITS) as policy:
        with pytest.raises(PolicyFault) as fault:
            policy(VIEW, np.random.default_rng(0))
    assert fault.value.failure is Failure.POLICY_ERROR
    assert "unreadable reply" in fault.value.detail
    assert not target.exists()


def test_sigterm_to_the_process_group_does_not_crash_the_policy_mid_trial(tmp_path):
    # A CI job's cancel signals the whole process group, the policy's child included: the run
    # ends after its trial (exit 128 + 15) and that trial is the policy's answer, not a crash.
    out = tmp_path / "run"
    command = [
        sys.executable, "-m", "simgrasp.cli.main", "run", "--objects", "banana", "--trials",
        "3", "--policy", "tests.misbehaving_policies:slow:1.5", "--out", str(out),
    ]  # fmt: skip
    process = subprocess.Popen(command, stderr=subprocess.PIPE, text=True, start_new_session=True)
    assert process.stderr is not None
    for line in process.stderr:  # the first trial's progress line: the second call is on
        if line.startswith("[   1/3]"):
            break
    time.sleep(0.5)
    os.killpg(process.pid, signal.SIGTERM)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 128 + signal.SIGTERM, err
    rows = read_trials(out)
    assert [r.failure for r in rows] == [Failure.NO_CANDIDATE] * len(rows)
    assert 1 <= len(rows) < 3
