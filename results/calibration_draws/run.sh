#!/usr/bin/env bash
# Are the intervals over calibration draws honest? The main job (24 objects x 10 trials, 5
# calibration draws, the shipped detector) on ten more run seeds; seed 0 is results/main/default.
# Then: does the pooled rate of all eleven runs lie inside each run's 95 % interval, and how
# does success fall with the calibration's error (every draw of every run)?
# Run from the repository root: bash results/calibration_draws/run.sh
set -euo pipefail
export MUJOCO_GL="${MUJOCO_GL:-egl}"
simgrasp run --seeds 1,2,3,4,5,6,7,8,9,10 --out results/calibration_draws --workers 2 --quiet --resume
python scripts/results/calibration_draws/coverage.py results/main/default results/calibration_draws/seed-* \
  --out results/calibration_draws/coverage.md
python scripts/results/main/success_vs_calibration.py results/main/default results/calibration_draws/seed-* \
  --out results/calibration_draws/success_vs_calibration.png
