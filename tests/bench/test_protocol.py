"""The protocol presets, each run for real: what they record, sense and select."""

from __future__ import annotations

import json

import numpy as np
import pytest

from simgrasp.analysis.report import read_trials
from simgrasp.bench.protocol import PROTOCOLS, get_protocol
from simgrasp.bench.run_folder import RUN_FILE
from simgrasp.bench.runner import protocol_calibration, run_benchmark, trial_list
from simgrasp.bench.trial import TrialConfig
from simgrasp.errors import UserError
from simgrasp.grasp.outcome import Failure
from simgrasp.grasp.rectangle import Detections
from simgrasp.objects.materials import get_material
from simgrasp.policies import NamedPolicy, make_policy
from simgrasp.sim.perturbation import combined_perturbations

pytestmark = pytest.mark.sim


def test_an_unknown_protocol_lists_the_valid_ones():
    with pytest.raises(UserError, match="valid protocols: paper, ideal, clutter"):
        get_protocol("pile")


@pytest.mark.parametrize("name", [n for n in PROTOCOLS if not get_protocol(n).clutter])
def test_each_preset_runs_and_is_recorded_in_every_row_and_run_json(box, tmp_path, name):
    config = TrialConfig(protocol=get_protocol(name))
    specs = trial_list([box], trials=2, run_seed=0)
    run_benchmark(specs, "oracle", make_policy("oracle"), tmp_path / name, config)
    rows = read_trials(tmp_path / name)
    protocol = get_protocol(name)
    assert all(r.protocol == name and r.depth_sensor == protocol.depth_sensor for r in rows)
    low, high = get_material(box.material).friction_range
    assert all(low <= r.object_friction <= high for r in rows)
    assert len({r.object_friction for r in rows}) == 2  # drawn per trial
    assert sum(r.success for r in rows) >= 1
    record = json.loads((tmp_path / name / RUN_FILE).read_text())
    assert record["inputs"]["config"]["protocol"]["name"] == name
    assert record["calibration"]["sensor"] == ("kinect" if name == "paper" else None)
    assert record["calibration"]["error_mm"] == rows[0].calibration_error_mm
    if name == "ideal":  # the simulator's table and exact markers
        assert all(r.table_height_m == 0.0 for r in rows)
        assert rows[0].calibration_error_mm < 0.5
    else:  # the table seen in noisy depth, through a noisy calibration
        assert all(r.table_height_m != 0.0 and abs(r.table_height_m) < 0.003 for r in rows)
        assert 0.3 < rows[0].calibration_error_mm < 3.0


def _low_scores(view, rng) -> Detections:
    """One good rectangle (the view's first ground truth) scored below the threshold."""
    return Detections(view.ground_truth[:1], np.array([0.3]))


@pytest.mark.parametrize(("name", "executed"), [("paper", False), ("ideal", True)])
def test_only_ideal_falls_back_to_the_top1_rectangle(box, tmp_path, name, executed):
    config = TrialConfig(protocol=get_protocol(name))
    specs = trial_list([box], trials=1, run_seed=0)
    low = NamedPolicy("low", _low_scores, privileged=True)  # it reads the ground truth
    run_benchmark(specs, "low", low, tmp_path / name, config)
    (row,) = read_trials(tmp_path / name)
    assert row.n_ground_truth > 0
    if executed:
        assert row.grasp is not None and row.failure is not Failure.NO_CANDIDATE
    else:
        assert row.failure is Failure.NO_CANDIDATE and row.grasp is None
        assert row.score == pytest.approx(0.3)


def test_the_calibration_noise_follows_the_run_seed():
    config = TrialConfig()
    errors = {seed: protocol_calibration(config, seed).error_m for seed in (0, 0, 1)}
    assert protocol_calibration(config, 0).error_m == errors[0]
    assert errors[0] != errors[1]


def test_a_perturbed_run_records_each_trials_perturbation(box, tmp_path):
    config = TrialConfig(perturbations=combined_perturbations(["camera", "lighting"]))
    specs = trial_list([box], trials=2, run_seed=0)
    run_benchmark(specs, "oracle", make_policy("oracle"), tmp_path / "run", config)
    rows = read_trials(tmp_path / "run")
    shifts = [row.perturbation["camera_shift_m"] for row in rows]
    assert shifts[0] != shifts[1] and all(max(map(abs, s)) <= 0.005 for s in shifts)
    assert all(row.n_ground_truth > 0 for row in rows)  # labelled from the moved camera
