#!/usr/bin/env bash
# Clutter at scale (issue 31, item 3): pca, the shipped detector, GG-CNN and the oracle on the
# identical scenes, SCENES listed per arrangement (default 100, as the committed seed-0 pile
# compare: a scene where fewer than 3 objects come to rest is skipped, 7 of 100 in piles at
# seed 0) at seeds 0, 1 and 2 (each seed its own scene list and calibration draw), paired
# scene by scene by `compare`. Restartable: every compare resumes (each policy's finished
# scenes are kept), and a folder whose compare is committed under RESULTS is not run again
# (the run folders under OUT are not kept between sessions; the committed compares are).
# About 18 minutes a folder on 2 cores; WORKERS=N to use more processes.
# Run from the repository root: bash scripts/results/clutter_scale/run.sh
set -euo pipefail
export MUJOCO_GL="${MUJOCO_GL:-egl}"
SCENES="${SCENES:-100}"
WORKERS="${WORKERS:-2}"
OUT="${OUT:-runs/clutter_scale}"
RESULTS="${RESULTS:-results/clutter_scale}"
for seed in 0 1 2; do
  for arrangement in pile packed; do
    name="$arrangement-s$seed"
    if [ -f "$RESULTS/$name/compare.json" ] && [ ! -d "$OUT/$name" ]; then
      echo "$name: committed in $RESULTS/$name, not run again"
      continue
    fi
    simgrasp compare pca default=policies/default.pt ggcnn=policies/ggcnn.pt oracle \
      --protocol clutter --arrangement "$arrangement" --trials "$SCENES" --seed "$seed" \
      --out "$OUT/$name" --workers "$WORKERS" --quiet --resume
  done
done
