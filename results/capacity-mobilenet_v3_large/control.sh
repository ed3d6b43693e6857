#!/usr/bin/env bash
# The control for train.sh's leg 1: the shipped architecture (MobileNetV3-small C4 RGD k = 4)
# trained by the same recipe from random weights (lr 0.002, inverse-time decay 0.0002 a step,
# --epochs 40, 2 threads, seed 0) for exactly as many steps as leg 1 took, so the two differ
# only in capacity; and the same 1,500 training images scored for retrain-sim_v5_13500's
# leg 4 (the small model at the end of the 40-epoch schedule).
#   results/capacity-mobilenet_v3_large/control.sh   # about 30 min of training on 2 cores
# Writes here: control_small.pt, its training output and log, eval_control_small_*.json,
# eval_retrain_leg4_train1500.json (leg 4's test tables are retrain-sim_v5_13500's
# eval_leg4_*.json) and paper_control_small/.
set -euo pipefail
cd "$(git -C "$(dirname "$0")" rev-parse --show-toplevel)"
export MUJOCO_GL=egl
S=.venv/bin/simgrasp
D=data/sim_v5_13500
H=results/capacity-mobilenet_v3_large
steps=$(wc -l < $H/leg1.log.jsonl)  # one line a step
$S train --data $D/images --images $D/generation.json:splits.train_images \
  --backbone mobilenet_v3_small --feature c4 --k 4 --input rgd --seed 0 \
  --epochs 40 --max-steps "$steps" --threads 2 --out $H/control_small.pt \
  | tee $H/train_control_small.txt
$H/evaluate.sh control_small $H/control_small.pt
$H/evaluate.sh retrain_leg4 results/retrain-sim_v5_13500/leg4.pt train1500
$S run --policy $H/control_small.pt --out $H/paper_control_small --workers 2 --quiet
echo "control done"
