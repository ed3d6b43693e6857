#!/usr/bin/env bash
# The shipped fine-tune's recipe (same initial checkpoint, 20 epochs, lr 0.001, seed 0) on
# sim_v5: sim_v4's images (same seed and settings), labelled by the free gripper that lifts,
# holds and judges as the arm does (104f96f). Then both checkpoints on sim_v5's held-out
# splits, their top-1s executed, and the new one under `paper`.
set -euo pipefail
cd /work/main
export MUJOCO_GL=egl
S=.venv/bin/simgrasp
R=runs/ft_v5
while ! grep -q '"totals"' data/sim_v5/generation.json 2>/dev/null; do sleep 15; done
$S train --data data/sim_v5/images --images data/sim_v5/generation.json:splits.train_images \
  --init runs/ancestor_sim_v2.pt --epochs 20 --lr 0.001 --threads 2 --seed 0 --out $R/ft_v5.pt
for ckpt in ft_v5 shipped; do
  C=$R/ft_v5.pt; [ $ckpt = shipped ] && C=policies/default.pt
  for split in image object; do
    $S eval --data data/sim_v5/images --checkpoint $C \
      --images data/sim_v5/generation.json:splits.${split}_test_images --simulate data/sim_v5 --workers 2 \
      --json $R/eval_${ckpt}_${split}.json --rows $R/rows_${ckpt}_${split}.jsonl --threads 1
  done
done
$S run --policy $R/ft_v5.pt --out $R/paper --workers 2 --quiet
echo PIPELINE DONE
