#!/usr/bin/env bash
# Issue 13's one untried lever, capacity, at a size this 2-core CPU can train: MobileNetV3-large
# C4 RGD k = 4 (0.87 s a step here, leg 1's median, against MobileNetV3-small's 0.32 s and
# ResNet-50's 4.4 s, results/detector_speed/resnet50_cpu_train_steps.txt), from random
# weights (no ImageNet weights can be downloaded, and no large ancestor exists), on the same
# sim_v5_13500 training split as results/retrain-sim_v5_13500, with the from-scratch RGD
# defaults (lr 0.002, inverse-time decay 0.0002 a step), --epochs 40, 2 threads, seed 0. Each
# leg runs LEG_MINUTES of wall time (85 by default) and --resumes the committed checkpoint of
# the leg before, so the schedule spans sessions.
#
#   results/capacity-mobilenet_v3_large/train.sh [LEG]   # 1, 2, ...
#
# Writes here: legLEG.pt (with optimiser state: the next leg resumes from it), its training
# output and log, its held-out tables (evaluate.sh: the two test splits and 1,500 training
# images; the shipped checkpoint's training images once, its test tables being
# retrain-sim_v5_13500's eval_shipped_*.json), and its `paper` run (paper_legLEG/);
# retrain-sim_v5_13500/more.sh LEG results/capacity-mobilenet_v3_large runs the other sets.
set -euo pipefail
cd "$(git -C "$(dirname "$0")" rev-parse --show-toplevel)"
export MUJOCO_GL=egl
leg=${1:-1}
S=.venv/bin/simgrasp
D=data/sim_v5_13500
H=results/capacity-mobilenet_v3_large
grep -q '"totals"' $D/generation.json || { echo "$D is not finished: resume its dataset command" >&2; exit 2; }
if [ "$leg" = 1 ]; then
  start=(--backbone mobilenet_v3_large --feature c4 --k 4 --input rgd --seed 0)
else
  start=(--resume $H/leg$((leg - 1)).pt)
fi
$S train --data $D/images --images $D/generation.json:splits.train_images "${start[@]}" \
  --epochs 40 --max-minutes "${LEG_MINUTES:-85}" --threads 2 --out $H/leg$leg.pt \
  | tee $H/train_leg$leg.txt
$H/evaluate.sh leg$leg $H/leg$leg.pt
[ -f $H/eval_shipped_train1500.json ] || $H/evaluate.sh shipped policies/default.pt train1500
$S run --policy $H/leg$leg.pt --out $H/paper_leg$leg --workers 2 --quiet
echo "leg $leg done"
