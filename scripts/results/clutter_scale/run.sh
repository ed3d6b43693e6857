#!/usr/bin/env bash
# Clutter at scale (issue 31, item 3): pca, the shipped detector, GG-CNN and the oracle on the
# identical scenes, SCENES per arrangement (default 100) at seeds 0, 1 and 2 (each seed its own
# scene list and calibration draw), paired scene by scene by `compare`. Restartable: every
# compare resumes (each policy's finished scenes are kept). Hours on 2 cores; WORKERS=N to use
# more processes. Run from the repository root: bash scripts/results/clutter_scale/run.sh
set -euo pipefail
export MUJOCO_GL="${MUJOCO_GL:-egl}"
SCENES="${SCENES:-100}"
WORKERS="${WORKERS:-2}"
OUT="${OUT:-runs/clutter_scale}"
for seed in 0 1 2; do
  for arrangement in pile packed; do
    # a compare committed under results/ whose rows are not here (pile, seed 0) is not redone;
    # summary.py reads its compare.json
    [ -f "results/clutter_scale/$arrangement-s$seed/compare.json" ] \
      && [ ! -d "$OUT/$arrangement-s$seed" ] && continue
    simgrasp compare pca default=policies/default.pt ggcnn=policies/ggcnn.pt oracle \
      --protocol clutter --arrangement "$arrangement" --trials "$SCENES" --seed "$seed" \
      --out "$OUT/$arrangement-s$seed" --workers "$WORKERS" --quiet --resume
  done
done
