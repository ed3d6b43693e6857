#!/usr/bin/env bash
# Issue 13's >= 10,000-image retraining on data labelled by the free gripper that lifts, holds
# and judges as the arm does (104f96f): sim_v5 extended to 13,500 images, as sim_v4_13500
# extended sim_v4. The first leg repeats results/retrain-sim_v4_13500's recipe exactly (from
# the sim_v2 checkpoint 483148d, lr 0.001, decay 0.0002, --epochs 40, 2 threads, seed 0) and
# stops at its step count (5,394: what 28 minutes gave it), so the two differ only in their
# labels; later legs --resume the same schedule (LEG_MINUTES of wall time each, 60 by
# default), a checkpoint per leg, so training spans sessions.
#
#   cp -a data/sim_v5 data/sim_v5_13500      # its 2000 images are the first 2000
#   simgrasp dataset --out data/sim_v5_13500 --images 13500 --objects 120 --seed 4 --workers 2
#   results/retrain-sim_v5_13500/train.sh [LEG]   # LEG 1 (5,394 steps, about 28 min), then 2, 3, ...
#
# Writes runs/retrain_v5_13500/leg<LEG>.pt (+ .log.jsonl), the held-out tables of each leg
# (eval_leg<LEG>_{image,object}.json here) and a `paper` run (runs/retrain_v5_13500/paper_leg<LEG>).
set -euo pipefail
cd "$(git -C "$(dirname "$0")" rev-parse --show-toplevel)"
export MUJOCO_GL=egl
leg=${1:-1}
S=.venv/bin/simgrasp
D=data/sim_v5_13500
R=runs/retrain_v5_13500
H=results/retrain-sim_v5_13500
mkdir -p $R
grep -q '"totals"' $D/generation.json || { echo "$D is not finished: resume its dataset command" >&2; exit 2; }
if [ "$leg" = 1 ]; then
  start=(--init runs/ancestor_sim_v2.pt --max-steps 5394)
else
  start=(--resume $R/leg$((leg - 1)).pt --max-minutes "${LEG_MINUTES:-60}")
fi
$S train --data $D/images --images $D/generation.json:splits.train_images "${start[@]}" \
  --epochs 40 --lr 0.001 --threads 2 --seed 0 --out $R/leg$leg.pt \
  | tee $H/train_leg$leg.txt
cp $R/leg$leg.log.jsonl $H/train_leg$leg.log.jsonl
for split in image object; do
  $S eval --data $D/images --checkpoint $R/leg$leg.pt --threads 2 \
    --images $D/generation.json:splits.${split}_test_images --json $H/eval_leg${leg}_$split.json
done
$S run --policy $R/leg$leg.pt --out $R/paper_leg$leg --workers 2 --quiet
echo "leg $leg done"
