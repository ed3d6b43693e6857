"""The trial meter against MuJoCo's own clock, the oracle's nested work, and unchanged rows."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from simgrasp.bench.runner import protocol_calibration, trial_list
from simgrasp.bench.trial import ObjectSession, TrialConfig, run_trial
from simgrasp.bench.trial_cost import WorkMeter, format_trial_cost, measure_trial_cost
from simgrasp.cli.main import main
from simgrasp.policies import make_policy
from tests.helpers import box_asset

pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def box(tmp_path_factory):
    return box_asset(tmp_path_factory.mktemp("box"), (0.05, 0.04, 0.04), 0.1)


def _metered_trial(box, policy_name: str):
    """One trial run plainly, then again with the meter: both records, the meter, and the
    simulated time of the metered trial's world [s]."""
    config = TrialConfig()
    calibration = protocol_calibration(config, 0)
    policy = make_policy(policy_name)
    session = ObjectSession(box, config)
    try:
        plain = run_trial(session, 0, 7, policy_name, policy, calibration, config)
        meter = WorkMeter()
        with meter.installed():
            metered = run_trial(
                session, 0, 7, policy_name, meter.metered_policy(policy), calibration, config
            )
        simulated_s = session.world.data.time
        timestep_s = session.world.model.opt.timestep
    finally:
        session.close()
    return plain, metered, meter, simulated_s, timestep_s


def test_the_meter_counts_every_physics_step_and_changes_no_row(box):
    plain, metered, meter, simulated_s, timestep_s = _metered_trial(box, "pca")
    assert replace(plain, timings={}) == replace(metered, timings={})
    # the world was reset at the trial's start: its clock counts the trial's steps
    assert meter.tally["physics"].units == round(simulated_s / timestep_s)
    assert meter.tally["physics"].units > meter.tally["physics"].calls > 100
    assert meter.tally["ik"].units > 50  # the approach and lift stream IK every tick
    assert meter.tally["render"].units == 2  # colour, then depth with segmentation
    assert meter.tally["policy"].units == 1
    measured = sum(t.seconds for t in meter.tally.values())
    assert 0.0 < measured < metered.timings["total"]


def test_the_oracles_verification_counts_as_physics_not_as_policy(box):
    _, metered, meter, simulated_s, timestep_s = _metered_trial(box, "oracle")
    # the oracle executed grasps and rewound them: more steps ran than the world's clock shows
    assert meter.tally["physics"].units > round(simulated_s / timestep_s)
    assert meter.tally["policy"].seconds < metered.timings["policy"]


def test_trial_cost_report_reads_and_prints(box):
    specs = trial_list([box], 2, 0)
    cost = measure_trial_cost(specs, "pca", make_policy("pca"), TrialConfig())
    assert cost.trials == 2 and cost.successes == 2
    assert cost.per_trial["physics"]["units"] > 100
    total = sum(v["seconds"] for v in cost.per_trial.values())
    assert total == pytest.approx(cost.trial_s)


def test_bench_trials_command_writes_json(tmp_path, capsys):
    out = tmp_path / "bench.json"
    code = main(
        ["bench", "trials", "--policy", "pca", "--objects", "banana", "--workers", "1",
         "--json", str(out)]
    )  # fmt: skip
    assert code == 0
    report = json.loads(out.read_text())
    assert report["trials"] == 1 and report["throughput"][0]["workers"] == 1
    assert set(report["per_trial"]) == {"physics", "ik", "render", "policy", "other"}
    assert "physics" in capsys.readouterr().out
    assert "trials/min" in format_trial_cost(report)
