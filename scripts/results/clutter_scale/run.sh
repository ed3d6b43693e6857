#!/usr/bin/env bash
# Clutter at scale (issue 31, item 3): pca, the shipped detector, GG-CNN and the oracle on the
# identical scenes, SCENES listed per arrangement (default 110: a scene where fewer than 3
# objects come to rest is skipped, 7 of 100 in piles at seed 0, so about 102 remain; if fewer
# than 100 do, SCENES=120 extends the runs) at seeds 0, 1 and 2 (each seed its own scene list
# and calibration draw), paired scene by scene by `compare`. Restartable: every compare
# resumes (each policy's finished scenes are kept). Hours on 2 cores; WORKERS=N to use more
# processes. Run from the repository root: bash scripts/results/clutter_scale/run.sh
set -euo pipefail
export MUJOCO_GL="${MUJOCO_GL:-egl}"
SCENES="${SCENES:-110}"
WORKERS="${WORKERS:-2}"
OUT="${OUT:-runs/clutter_scale}"
for seed in 0 1 2; do
  for arrangement in pile packed; do
    simgrasp compare pca default=policies/default.pt ggcnn=policies/ggcnn.pt oracle \
      --protocol clutter --arrangement "$arrangement" --trials "$SCENES" --seed "$seed" \
      --out "$OUT/$arrangement-s$seed" --workers "$WORKERS" --quiet --resume
  done
done
