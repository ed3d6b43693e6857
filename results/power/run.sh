#!/usr/bin/env bash
# Is the shipped detector above pca with five times the trials? 24 objects x 50 trials on a
# new trial list (seed 1, independent of the seed-0 lists of results/main and
# results/hole_lifting/paper), under `paper`, at 680723c or later (hole lifting, the
# pregrasp re-solve); and the glass* row's RGB model on the same glass trials, so the glass
# can be counted as the paper counts it. The pair is all50/compare.md; the glass* counts
# left the tree after 673a4d1 (git show 673a4d1:results/comparisons/power_glass_star.md).
#
#   results/power/run.sh              # about 8 minutes with 2 workers on the 2-core Xeon
set -euo pipefail
cd "$(git -C "$(dirname "$0")" rev-parse --show-toplevel)"
export MUJOCO_GL=egl
H=results/power
S=.venv/bin/simgrasp
W="--workers ${WORKERS:-2} --quiet --resume"
$S compare pca policies/default.pt --trials 50 --seed 1 --out $H/all50 $W
$S run --objects glass --trials 50 --seed 1 --policy results/glass_rgb/ft_rgb/ft_rgb.pt \
  --out $H/glass_star $W
echo "power done"
