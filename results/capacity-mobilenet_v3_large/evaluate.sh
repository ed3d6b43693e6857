#!/usr/bin/env bash
# Held-out tables of one checkpoint on sim_v5_13500's two test splits and on a fixed sample
# of 1,500 of its training images (train_sample.py; train against test says whether a model
# underfits):
#   results/capacity-mobilenet_v3_large/evaluate.sh NAME CHECKPOINT [SPLIT ...]
# SPLITs: image, object, train1500 (all three by default; a checkpoint whose test tables
# results/retrain-sim_v5_13500 already holds needs only train1500).
# Writes eval_NAME_SPLIT.json here.
set -euo pipefail
cd "$(git -C "$(dirname "$0")" rev-parse --show-toplevel)"
name=${1:?usage: evaluate.sh NAME CHECKPOINT}
checkpoint=${2:?usage: evaluate.sh NAME CHECKPOINT}
shift 2
splits=(image object train1500)
if [ $# -gt 0 ]; then splits=("$@"); fi
D=data/sim_v5_13500
H=results/capacity-mobilenet_v3_large
.venv/bin/python scripts/$H/train_sample.py $D/generation.json $H/train1500.json
for split in "${splits[@]}"; do
  ids=$D/generation.json:splits.${split}_test_images
  [ $split = train1500 ] && ids=$H/train1500.json:images
  .venv/bin/simgrasp eval --data $D/images --checkpoint "$checkpoint" --threads 2 --images $ids \
    --json $H/eval_${name}_$split.json
done
