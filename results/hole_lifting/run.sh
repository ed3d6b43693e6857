#!/usr/bin/env bash
# The rows after hole lifting (17b27d6: a rectangle on a depth hole, the transparent glass
# under the Kinect-like sensor, is read at the top that the hole's outline gives on the
# sensed table; simgrasp.grasp.silhouette), re-run at 680723c (a pregrasp that the IK from
# the ready pose misses is solved again from the grasp's solution). Only rectangles without
# depth and trials `unreachable` at the pregrasp are affected:
#
# - paper/: the README's `paper` comparison again (oracle, pca, the shipped detector; 24
#   objects x 10, seed 0);
# - glass_star/: the paper's `glass*` row, the RGB model ft_rgb on the glass under `paper`
#   and `ideal`, and on all 24 objects under `paper` (ft_rgb_all/);
# - ideal/ and heldout/: the README's `ideal` comparison and its 32 held-out meshes x 5
#   under `paper` again.
#
# The glass counted by the RGB model: results/comparisons/hole_lifting_glass_star.md
# (python scripts/results/comparisons/compare_committed_runs.py). The rows from before hole
# lifting (results/paper, ideal, heldout) and the pairs with them left the tree after
# 673a4d1 (git show 673a4d1:results/comparisons/hole_lifting_paper.md).
#
#   results/hole_lifting/run.sh       # about 12 minutes with 2 workers on a 2-core Xeon
set -euo pipefail
cd "$(git -C "$(dirname "$0")" rev-parse --show-toplevel)"
export MUJOCO_GL=egl
H=results/hole_lifting
S=.venv/bin/simgrasp
RGB=results/glass_rgb/ft_rgb/ft_rgb.pt
W="--workers ${WORKERS:-2} --quiet --resume"
$S compare oracle pca policies/default.pt --trials 10 --seed 0 --out $H/paper $W
for protocol in paper ideal; do
  $S run --objects glass --trials 10 --policy $RGB --protocol $protocol --out $H/glass_star/$protocol $W
done
$S run --policy $RGB --out $H/glass_star/ft_rgb_all $W
$S compare oracle pca policies/default.pt --trials 10 --seed 0 --protocol ideal --out $H/ideal $W
SCRATCH=$(mktemp -d)
MESHES=$SCRATCH/heldout  # the folder's name is the comparison's scope
.venv/bin/python -m simgrasp.objects.generators.heldout --out "$MESHES" --seed 0 --per-kind 8
$S compare oracle pca policies/default.pt --objects-dir "$MESHES" --trials 5 --seed 0 \
  --out $H/heldout $W
rm -rf "$SCRATCH"
echo "hole_lifting done"
