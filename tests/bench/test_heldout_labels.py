"""The labeller and the oracle on shapes nobody tuned them on: for each held-out kind, a
generated mesh is decomposed as a user's mesh is, and the oracle finds a ground-truth grasp
that the free gripper verifies, in real trials under the ``paper`` protocol."""

from __future__ import annotations

import pytest

from simgrasp.bench.runner import protocol_calibration
from simgrasp.bench.trial import ObjectSession, TrialConfig, run_trial, trial_seed
from simgrasp.grasp.outcome import Failure
from simgrasp.objects import load_objects_dir
from simgrasp.objects.generators.heldout import HELDOUT_KINDS, generate_heldout_set
from simgrasp.objects.meshfile import write_obj
from simgrasp.policies import make_policy

pytestmark = [pytest.mark.sim, pytest.mark.slow]  # CoACD decomposes four meshes

TRIALS = 3


@pytest.fixture(scope="module")
def heldout_assets(tmp_path_factory):
    folder = tmp_path_factory.mktemp("heldout")
    for kind, meshes in generate_heldout_set(seed=0, per_kind=1).items():
        (folder / kind).mkdir()
        write_obj(meshes[0], folder / kind / f"{kind}_0.obj")
    assets, warnings = load_objects_dir(folder, cache_dir=tmp_path_factory.mktemp("cache"))
    # every kind is accepted; the only warning: a blob that would topple as given is turned
    assert len(assets) == len(HELDOUT_KINDS)
    assert all("turned onto its most likely stable pose" in w for w in warnings)
    return {asset.category: asset for asset in assets}


@pytest.mark.parametrize("kind", list(HELDOUT_KINDS))
def test_the_oracle_finds_a_verified_grasp_on_each_heldout_kind(heldout_assets, kind):
    asset = heldout_assets[kind]
    config = TrialConfig()
    session = ObjectSession(asset, config)
    calibration = protocol_calibration(config, 0)
    oracle = make_policy("oracle")
    rows = [
        run_trial(session, i, trial_seed(0, asset.name, i), "oracle", oracle, calibration, config)
        for i in range(TRIALS)
    ]
    session.close()
    assert all(row.n_ground_truth > 0 for row in rows), [r.n_ground_truth for r in rows]
    verified = [row for row in rows if row.failure is not Failure.NO_CANDIDATE]
    assert verified, "no view had a ground-truth grasp that held in verification"
    assert any(row.success for row in verified), [r.failure for r in verified]
