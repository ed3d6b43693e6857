#!/usr/bin/env bash
# What bounds the detector under `paper`: the selection rule or the sensing?
#
# - selection: each checkpoint under `paper` with only its best-scored rectangle offered to
#   the trial (top_scored.py), against its committed centre-closest run;
# - sensing: `paper` with exact depth (--depth-sensor ideal; the calibration and the table
#   are still sensed), for the checkpoints and pca.
#
# The pairs are in results/comparisons/paper_bound_*.{md,json}
# (python scripts/results/comparisons/compare_committed_runs.py).
#
#   results/paper_bound/run.sh        # WORKERS=1 by default (the rows do not depend on it)
set -euo pipefail
cd "$(git -C "$(dirname "$0")" rev-parse --show-toplevel)"
export MUJOCO_GL=egl PYTHONPATH=scripts/results/paper_bound
H=results/paper_bound
run() { .venv/bin/simgrasp run --workers "${WORKERS:-1}" --quiet --resume "$@"; }
for checkpoint in policies/default.pt results/retrain-sim_v5_13500/leg2.pt; do
  name=$(basename "$checkpoint" .pt)
  run --policy "top_scored:top1:$checkpoint" --out $H/top1_$name
  run --policy "$checkpoint" --depth-sensor ideal --out $H/exact_depth_$name
done
run --policy pca --depth-sensor ideal --out $H/exact_depth_pca
