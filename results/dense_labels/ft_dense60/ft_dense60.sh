#!/usr/bin/env bash
# The shipped fine-tune's recipe from the same initial checkpoint on the same training images,
# with their labels verified on 60 candidates per image instead of 20. Its log, checkpoint
# and `paper` rows left the tree after 673a4d1:
# git show 673a4d1:results/dense_labels/ft_dense60/ft_dense60.txt (and so on).
set -euo pipefail
cd /work/main
export MUJOCO_GL=egl
S=.venv/bin/simgrasp
while ! grep -q totals data/sim_v4_train_dense60/relabel.json 2>/dev/null; do sleep 15; done
while pgrep -f "ci_s20" > /dev/null; do sleep 15; done
mkdir -p runs/ft_dense60
$S train --data data/sim_v4_train_dense60/images --images data/sim_v4_train_dense60/relabel.json:images \
  --init runs/ancestor_sim_v2.pt --epochs 20 --lr 0.001 --threads 2 --seed 0 --out runs/ft_dense60/ft_dense60.pt
for split in image object; do
  $S eval --data data/sim_v4_test_dense120/images --checkpoint runs/ft_dense60/ft_dense60.pt \
    --images data/sim_v4/generation.json:splits.${split}_test_images --simulate data/sim_v4 --workers 2 \
    --json runs/ft_dense60/eval_${split}.json --rows runs/ft_dense60/rows_${split}.jsonl --threads 1
done
$S run --policy runs/ft_dense60/ft_dense60.pt --out runs/ft_dense60/paper --workers 2 --quiet
echo FT DONE
