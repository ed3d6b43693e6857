#!/usr/bin/env bash
# The other committed sets for leg LEG of train.sh (504 paired library trials, the 32
# held-out meshes, `ideal`), as results/label_physics/ft_v5/ft_v5_more.sh ran them for ft_v5:
#   results/retrain-sim_v5_13500/more.sh [LEG [FOLDER]]
# Runs FOLDER/leg<LEG>.pt (FOLDER: this one by default; results/capacity-mobilenet_v3_large
# for its legs) and writes all21_leg<LEG>/, heldout_leg<LEG>/ and ideal_leg<LEG>/ in FOLDER.
set -euo pipefail
cd "$(git -C "$(dirname "$0")" rev-parse --show-toplevel)"
export MUJOCO_GL=egl
leg=${1:-1}
S=.venv/bin/simgrasp
H=${2:-results/retrain-sim_v5_13500}
M=runs/heldout_meshes
[ -d $M ] || .venv/bin/python -m simgrasp.objects.generators.heldout --out $M --seed 0 --per-kind 8
$S run --policy $H/leg$leg.pt --trials 21 --out $H/all21_leg$leg --workers 2 --quiet
$S run --objects-dir $M --trials 5 --policy $H/leg$leg.pt --out $H/heldout_leg$leg --workers 2 --quiet
$S run --policy $H/leg$leg.pt --protocol ideal --out $H/ideal_leg$leg --workers 2 --quiet
echo "more $leg done"
