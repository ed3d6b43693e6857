"""Choose the trial pipeline's free constants on training objects, never on benchmark objects.

Constants of the grasp pipeline that were first set by looking at the 24 benchmark objects
are re-chosen here on a training library (procedural instances of the familiar families and
generic shapes, seed 7, none of them a benchmark mesh): every setting of a small grid runs
the ``oracle`` and ``pca`` policies on the same trials under the ``paper`` protocol, and
prints the success counts. Two grids:

- ``clearance`` (the default): the fingertip clearance above the table
  (``ExecutionConfig.fingertip_clearance_m``) and the approach cone
  (``TrialConfig.max_approach_tilt_deg``); output ``tuning.txt``.
- ``depth``: how far the TCP goes beyond the grasp point (``ExecutionConfig.grasp_depth_m``)
  and the opening margin (``GraspPointConfig.opening_margin_m``); output
  ``tuning_depth.txt``.

The README's constants table cites the outputs. Usage (from the repository root, about 20
minutes per grid on one core):

    python scripts/results/tuning/tune_pipeline_constants.py > results/tuning/tuning.txt
    python scripts/results/tuning/tune_pipeline_constants.py depth > results/tuning/tuning_depth.txt
"""

from __future__ import annotations

import sys
import tempfile
from dataclasses import replace
from pathlib import Path

from simgrasp.bench.runner import protocol_calibration
from simgrasp.bench.trial import ObjectSession, TrialConfig, run_trial, trial_seed
from simgrasp.datagen.training_library import (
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
POLICIES = ("oracle", "pca")


def clearance_setting(clearance_m: float, tilt_deg: float) -> TrialConfig:
    """The default config with fingertip clearance [m] and approach cone [deg]."""
    base = TrialConfig()
    return replace(
        base,
        max_approach_tilt_deg=tilt_deg,
        execution=replace(base.execution, fingertip_clearance_m=clearance_m),
    )


def depth_setting(depth_m: float, margin_m: float) -> TrialConfig:
    """The default config with grasp depth [m] and opening margin [m]."""
    base = TrialConfig()
    return replace(
        base,
        grasp_point=replace(base.grasp_point, opening_margin_m=margin_m),
        execution=replace(base.execution, grasp_depth_m=depth_m),
    )


#: Per grid: the two columns' headers and scale to print, the settings, and their config.
#: The clearance grid: the clearance at the cone in use, then the cone at the chosen
#: clearance; the depth grid: the depth at the margin in use, then the margin.
GRIDS = {
    "clearance": (
        ("clearance_mm", 1000.0, "tilt_deg", 1.0),
        (
            (0.002, 15.0),
            (0.003, 15.0),
            (0.004, 15.0),
            (0.006, 15.0),
            (0.008, 15.0),
            (0.004, 5.0),
            (0.004, 30.0),
        ),
        clearance_setting,
    ),
    "depth": (
        ("depth_mm", 1000.0, "margin_mm", 1000.0),
        ((0.01, 0.02), (0.02, 0.02), (0.03, 0.02), (0.02, 0.01), (0.02, 0.03)),
        depth_setting,
    ),
}


def main(grid: str) -> None:
    (first, first_scale, second, second_scale), settings, make_config = GRIDS[grid]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        forbidden = benchmark_sha256s()
        records = [build_instance(i, out, forbidden) for i in plan_library(LIBRARY_SEED, N_OBJECTS)]
        write_training_manifest(records, out)
        library = read_training_library(out)
        assets = [library.asset(name) for name in library.names()]
        print(f"training library: seed {LIBRARY_SEED}, {len(assets)} objects, {TRIALS} trials each")
        print("protocol paper; success counts per setting (same trials for every setting)")
        print(f"{first} {second} " + " ".join(f"{p:>12}" for p in POLICIES))
        for a, b in settings:
            config = make_config(a, b)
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
            print(
                f"{first_scale * a:>{len(first)}.0f} {second_scale * b:>{len(second)}.0f} {cells}",
                flush=True,
            )


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "clearance")
