#!/usr/bin/env bash
# sim_v5's 476 held-out images relabelled with 40 candidates (the coverage point of the sim_v4
# label budget) by the free gripper of 104f96f, and the shipped and ft_v5 checkpoints on them.
set -euo pipefail
cd /work/main
export MUJOCO_GL=egl
S=.venv/bin/simgrasp
R=runs/v5_dense40
$S relabel --data data/sim_v5 --images data/sim_v5/generation.json:splits.image_test_images \
  --images data/sim_v5/generation.json:splits.object_test_images --candidates 40 \
  --out data/sim_v5_test_dense40 --workers 2
for ckpt in shipped ft_v5; do
  C=results/label_physics/ft_v5/ft_v5.pt; [ $ckpt = shipped ] && C=policies/default.pt
  for split in image object; do
    $S eval --data data/sim_v5_test_dense40/images --checkpoint $C \
      --images data/sim_v5/generation.json:splits.${split}_test_images \
      --json $R/eval_${ckpt}_${split}.json --threads 2
  done
done
echo DENSE40 DONE
