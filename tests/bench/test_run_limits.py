"""Bounded, checked run arguments: the command line and the Python API refuse the same values
with the same words, in one line, before anything is written."""

from __future__ import annotations

import time

import pytest

import simgrasp
from simgrasp.bench.run_limits import MAX_SEED, MAX_TRIALS
from simgrasp.errors import UserError
from tests.helpers import run_cli


@pytest.mark.parametrize(
    ("option", "value", "message"),
    [
        ("--trials", "99999999999999999999", f"from 1 to {MAX_TRIALS}, got 99999999999999999999"),
        ("--trials", "0", f"must be a whole number from 1 to {MAX_TRIALS}, got 0"),
        ("--seed", "-5", f"must be a whole number from 0 to {MAX_SEED}, got -5"),
        ("--workers", "0", "must be a whole number from 1 to 512, got 0"),
        ("--workers", "-1", "must be a whole number from 1 to 512, got -1"),
        ("--policy-timeout", "0", "must be a number of seconds above 0, got 0.0"),
        ("--policy-timeout", "inf", "must be a number of seconds above 0, got inf"),
        ("--seeds", "1,-2", f"must be a whole number from 0 to {MAX_SEED}, got -2"),
    ],
)
def test_the_command_line_refuses_out_of_range_values_at_once(
    capsys, tmp_path, option, value, message
):
    started = time.perf_counter()
    code, _, err = run_cli(
        capsys, "run", "--objects", "banana", option, value, "--out", tmp_path / "r"
    )
    assert time.perf_counter() - started < 30  # no stall building a trial list
    assert code == 2
    [line] = err.strip().splitlines()
    assert line.startswith(f"simgrasp run: error: argument {option}: ") and line.endswith(message)
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize(
    ("settings", "message"),
    [
        ({"trials": 0}, f"trials must be a whole number from 1 to {MAX_TRIALS}, got 0"),
        ({"trials": "2"}, f"trials must be a whole number from 1 to {MAX_TRIALS}, got '2'"),
        ({"trials": 10**20}, f"trials must be a whole number from 1 to {MAX_TRIALS}, got 10"),
        ({"trials": True}, "trials must be a whole number"),
        ({"seed": -1}, f"seed must be a whole number from 0 to {MAX_SEED}, got -1"),
        ({"objects": None}, "objects must be a library selection"),
        ({"objects": []}, "objects is an empty list"),
        ({"protocol": "nonsense"}, "unknown protocol 'nonsense'; valid protocols: paper"),
    ],
)
def test_the_api_refuses_bad_settings_with_the_command_line_words(settings, message):
    with pytest.raises(UserError, match="^" + message.replace("(", r"\(").replace(")", r"\)")):
        simgrasp.Benchmark(**settings)


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        ({"policy": None}, "policy must be a spec"),
        ({"policy": "pca", "workers": 0}, "workers must be a whole number from 1 to 512, got 0"),
        ({"policy": "pca", "workers": -1}, "workers must be a whole number from 1 to 512, got -1"),
        ({"policy": "pca", "workers": "2"}, "workers must be a whole number"),
        ({"policy": "pca", "policy_timeout_s": 0}, "policy_timeout_s must be a number of seconds"),
    ],
)
def test_the_api_refuses_bad_run_arguments_before_writing_anything(tmp_path, arguments, message):
    bench = simgrasp.Benchmark(objects="banana", trials=1)
    with pytest.raises(UserError, match="^" + message):
        bench.run(out=tmp_path / "run", **arguments)
    assert not (tmp_path / "run").exists()


def test_the_command_line_and_the_api_say_the_same_about_trials(capsys):
    _, _, err = run_cli(capsys, "run", "--trials", "0")
    cli_words = err.strip().split("argument --trials: ")[1]
    with pytest.raises(UserError) as refused:
        simgrasp.Benchmark(trials=0)
    assert str(refused.value) == f"trials {cli_words}"
