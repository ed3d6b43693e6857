#!/usr/bin/env bash
# Issue 13's >= 10,000-image retraining on data labelled by the free gripper that lifts, holds
# and judges as the arm does (104f96f): sim_v5 extended to 13,500 images, as sim_v4_13500
# extended sim_v4. The first leg repeats results/retrain-sim_v4_13500's recipe exactly (from
# the sim_v2 checkpoint 483148d, lr 0.001, decay 0.0002, --epochs 40, 2 threads, seed 0) and
# stops at its step count (5,394: what 28 minutes gave it), so the two differ only in their
# labels; later legs --resume the same schedule (LEG_MINUTES of wall time each, 60 by
# default), a checkpoint per leg, so training spans sessions.
#
#   simgrasp dataset --out data/sim_v5_13500 --images 13500 --objects 120 --seed 4 --workers 2
#   results/retrain-sim_v5_13500/train.sh [LEG]   # LEG 1 (5,394 steps, about 28 min), then 2, 3, ...
#
# Writes runs/retrain_v5_13500/leg<LEG>.pt (+ .log.jsonl) and, here, a copy of it (the next
# leg resumes from that committed copy, so it runs on a new machine too), its training output
# and log, the dataset's generation.json, the held-out tables of the leg and of the shipped checkpoint
# on the same splits (eval_{leg<LEG>,shipped}_{image,object}.json) and its `paper` run
# (paper_leg<LEG>/).
set -euo pipefail
cd "$(git -C "$(dirname "$0")" rev-parse --show-toplevel)"
export MUJOCO_GL=egl
leg=${1:-1}
S=.venv/bin/simgrasp
D=data/sim_v5_13500
R=runs/retrain_v5_13500
H=results/retrain-sim_v5_13500
A=runs/ancestor_sim_v2.pt  # the sim_v2 checkpoint 483148d..., the default before cf2402b
mkdir -p $R
[ -f $A ] || { git show cf2402b^:policies/default.pt > $A.part && mv $A.part $A; }
grep -q '"totals"' $D/generation.json || { echo "$D is not finished: resume its dataset command" >&2; exit 2; }
if [ "$leg" = 1 ]; then
  start=(--init $A --max-steps 5394)
else
  start=(--resume $H/leg$((leg - 1)).pt --max-minutes "${LEG_MINUTES:-60}")
fi
$S train --data $D/images --images $D/generation.json:splits.train_images "${start[@]}" \
  --epochs 40 --lr 0.001 --threads 2 --seed 0 --out $R/leg$leg.pt \
  | tee $H/train_leg$leg.txt
cp $R/leg$leg.log.jsonl $H/train_leg$leg.log.jsonl
cp $R/leg$leg.pt $H/leg$leg.pt  # committed: the next leg resumes from it
cp $D/generation.json $H/dataset_generation.json
for split in image object; do
  $S eval --data $D/images --checkpoint $R/leg$leg.pt --threads 2 \
    --images $D/generation.json:splits.${split}_test_images --json $H/eval_leg${leg}_$split.json
  [ -f $H/eval_shipped_$split.json ] || $S eval --data $D/images --checkpoint policies/default.pt \
    --threads 2 --images $D/generation.json:splits.${split}_test_images --json $H/eval_shipped_$split.json
done
$S run --policy $R/leg$leg.pt --out $H/paper_leg$leg --workers 2 --quiet
echo "leg $leg done"
