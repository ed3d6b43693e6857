#!/usr/bin/env bash
# Held-out evaluation on the relabelled sim_v4 test images (120 candidates verified each).
# Its outputs (eval_*, rows_*, table2_*) left the tree after 673a4d1:
# git show 673a4d1:results/dense_labels/rows_default_object.jsonl (and so on).
set -euo pipefail
cd /work/main
export MUJOCO_GL=egl
S=.venv/bin/simgrasp
D=data/sim_v4_test_dense120/images
R=results/dense_labels
mkdir -p $R
# The retraining saw some of sim_v4's image-wise test images (its splits are sim_v4_13500's):
# object-wise only.
for m in default:policies/default.pt:image,object previous:runs/ancestor_sim_v2.pt:image,object retrain:runs/v5/v5.pt:object; do
  name=${m%%:*}; rest=${m#*:}; ckpt=${rest%%:*}; splits=${rest#*:}
  for split in ${splits//,/ }; do
    $S eval --data $D --checkpoint $ckpt --images data/sim_v4/generation.json:splits.${split}_test_images \
      --simulate data/sim_v4 --json $R/eval_${name}_${split}.json --rows results/dense_labels/rows_${name}_${split}.jsonl --threads 1
  done
done
for v in rgd-c4-k4 rgb-c4-k4 rgd-c5-k4 rgd-c4-k6; do
  for split in image object; do
    $S eval --data $D --checkpoint runs/table2_sim_v4/$v.pt --images data/sim_v4/generation.json:splits.${split}_test_images \
      --json $R/table2_${v}_${split}.json --threads 1
  done
done
echo EVAL DONE
