#!/usr/bin/env bash
# The shipped regression baselines (results/baselines/<label>.json, format 2: the trial list,
# every trial's outcome, the checkpoint's sha256) and the README's headline runs (results/main).
# The shipped detector's gate is the main job's trial list (24 objects x 10 trials, seed 0,
# 5 calibration draws; its run folder is the headline row); oracle, pca and ggcnn guard the
# loop on 24 x 2 trials, one draw. Run from the repository root:
#   bash results/baselines/run.sh
set -euo pipefail
export MUJOCO_GL="${MUJOCO_GL:-egl}"
W="--workers 2"
simgrasp regress --policy policies/default.pt --update --baseline results/baselines/default.json \
  --trials 10 --calibrations 5 --out results/main/default $W --quiet --overwrite
for policy in oracle pca ggcnn; do
  simgrasp regress --policy "$policy" --update --baseline "results/baselines/$policy.json" \
    --out "/tmp/simgrasp-baseline-$policy" $W --quiet --overwrite
done
# The headline rows of the other policies: the main job (`simgrasp run`'s defaults).
for policy in pca oracle; do
  simgrasp run --policy "$policy" --out "results/main/$policy" $W --quiet --overwrite
done
