#!/usr/bin/env bash
# The shipped fine-tune's recipe from the same initial checkpoint on the same training images
# and the same 20 candidates per image, their outcomes verified by executing each rectangle
# as a trial executes it (lifted from the sensed depth) instead of top-down.
set -euo pipefail
cd /work/main
export MUJOCO_GL=egl
S=.venv/bin/simgrasp
R=runs/lifted20
$S relabel --data data/sim_v4 --images data/sim_v4/generation.json:splits.train_images \
  --candidates 20 --execution lifted --out data/sim_v4_train_lifted20 --workers 2
$S train --data data/sim_v4_train_lifted20/images --images data/sim_v4_train_lifted20/relabel.json:images \
  --init runs/ancestor_sim_v2.pt --epochs 20 --lr 0.001 --threads 2 --seed 0 --out $R/lifted20.pt
for split in image object; do
  $S eval --data data/sim_v4_test_dense120/images --checkpoint $R/lifted20.pt \
    --images data/sim_v4/generation.json:splits.${split}_test_images --simulate data/sim_v4 --workers 2 \
    --json $R/eval_${split}.json --rows $R/rows_${split}.jsonl --threads 1
done
$S run --policy $R/lifted20.pt --out $R/paper --workers 2 --quiet
echo PIPELINE DONE
