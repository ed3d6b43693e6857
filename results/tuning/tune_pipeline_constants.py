"""Choose the trial pipeline's free constants on training objects, never on benchmark objects.

Two constants of the grasp pipeline were first set by looking at the 24 benchmark objects:
the fingertip clearance above the table (``ExecutionConfig.fingertip_clearance_m``) and the
approach cone (``TrialConfig.max_approach_tilt_deg``). This script re-chooses them on a
training library (procedural instances of the familiar families and generic shapes, seed
7, none of them a benchmark mesh): every setting of a small grid runs the ``oracle`` and
``pca`` policies on the same trials under the ``paper`` protocol, and prints the success
counts. The README's constants table cites the output, ``tuning.txt``.

Usage (from the repository root, about 20 minutes on one core):

    python results/tuning/tune_pipeline_constants.py > results/tuning/tuning.txt
"""

from __future__ import annotations

import tempfile
from dataclasses import replace
from pathlib import Path

from simgrasp.bench.runner import protocol_calibration
from simgrasp.bench.trial import ObjectSession, TrialConfig, run_trial, trial_seed
from simgrasp.datagen.training_objects import (
    benchmark_sha256s,
    build_instance,
    plan_library,
    read_training_library,
    write_training_manifest,
)
from simgrasp.policies import make_policy

LIBRARY_SEED = 7
N_OBJECTS = 32
TRIALS = 2
#: (fingertip clearance [m], approach cone [deg]) settings: the clearance at the cone in use,
#: then the cone at the chosen clearance.
SETTINGS = (
    (0.002, 15.0),
    (0.003, 15.0),
    (0.004, 15.0),
    (0.006, 15.0),
    (0.008, 15.0),
    (0.004, 5.0),
    (0.004, 30.0),
)
POLICIES = ("oracle", "pca")


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        forbidden = benchmark_sha256s()
        records = [build_instance(i, out, forbidden) for i in plan_library(LIBRARY_SEED, N_OBJECTS)]
        write_training_manifest(records, out)
        library = read_training_library(out)
        assets = [library.asset(name) for name in library.names()]
        print(f"training library: seed {LIBRARY_SEED}, {len(assets)} objects, {TRIALS} trials each")
        print("protocol paper; success counts per setting (same trials for every setting)")
        print("clearance_mm tilt_deg " + " ".join(f"{p:>12}" for p in POLICIES))
        for clearance_m, tilt_deg in SETTINGS:
            base = TrialConfig()
            config = replace(
                base,
                max_approach_tilt_deg=tilt_deg,
                execution=replace(base.execution, fingertip_clearance_m=clearance_m),
            )
            calibration = protocol_calibration(config, 0)
            counts = []
            for policy_name in POLICIES:
                policy = make_policy(policy_name)
                successes = 0
                for asset in assets:
                    session = ObjectSession(asset, config)
                    for trial in range(TRIALS):
                        seed = trial_seed(0, asset.name, trial)
                        row = run_trial(
                            session, trial, seed, policy_name, policy, calibration, config
                        )
                        successes += row.success
                    session.close()
                counts.append(successes)
            total = len(assets) * TRIALS
            cells = " ".join(f"{c:>5} / {total:<4}" for c in counts)
            print(f"{1000 * clearance_m:>12.0f} {tilt_deg:>8.0f} {cells}", flush=True)


if __name__ == "__main__":
    main()
