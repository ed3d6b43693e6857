#!/usr/bin/env bash
# The RGB model for the paper's glass* row, trained as the shipped RGD detector was rather
# than on Table II's equal 960-step budget: started from the shipped detector's weights
# (`--init` across input modes, as the paper's RGD models start from ImageNet's RGB weights),
# 20 epochs on sim_v5's training images (the ones the shipped detector was fine-tuned on,
# labelled by the fixed free gripper), the RGB schedule (lr 0.001, decay 0.0001), 2 threads,
# seed 0. Then its held-out tables, the glass under `paper` and `ideal`, and the 24 objects
# under `paper`. Everything lands in results/glass_rgb/ft_rgb/, the 1.7 MB checkpoint included.
set -euo pipefail
cd "$(git -C "$(dirname "$0")" rev-parse --show-toplevel)"
export MUJOCO_GL=egl
S=.venv/bin/simgrasp
D=data/sim_v5
R=runs/glass_rgb
H=results/glass_rgb/ft_rgb
mkdir -p $R $H
$S train --data $D/images --images $D/generation.json:splits.train_images --input rgb \
  --init policies/default.pt --epochs 20 --threads 2 --seed 0 --out $R/ft_rgb.pt | tee $H/train.txt
cp $R/ft_rgb.log.jsonl $H/train.log.jsonl && cp $R/ft_rgb.pt $H/ft_rgb.pt
for split in image object; do
  $S eval --data $D/images --checkpoint $R/ft_rgb.pt --threads 2 \
    --images $D/generation.json:splits.${split}_test_images --json $H/eval_$split.json
done
for protocol in paper ideal; do
  $S run --objects glass --trials 10 --policy $R/ft_rgb.pt --protocol $protocol \
    --out $H/glass_$protocol --workers 2 --quiet
done
$S run --policy $R/ft_rgb.pt --out $H/paper --workers 2 --quiet
echo "ft_rgb done"
