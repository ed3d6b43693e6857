#!/usr/bin/env bash
# The shipped regression baselines (results/baselines/<label>.json, format 2: the trial list,
# every trial's outcome, the checkpoint's sha256) and the README's headline runs (results/main).
# The shipped detector's gate is the main job's trial list doubled (24 objects x 20 trials,
# seed 0, 5 calibration draws: 480 trials, the list on which the checkpoint ladder's 5-point
# drop is flagged in 8 of 10 seeds); its first 10 trials per object are the main job, whose
# run folder is the headline row, extended with --resume. oracle, pca and ggcnn guard the
# loop on 24 x 2 trials, one draw. The shipped detector's clutter gates are 20 scenes of seed
# 0 per arrangement (results/baselines/clutter/<arrangement>.json), judged scene by scene.
# Run from the repository root:
#   bash results/baselines/run.sh
set -euo pipefail
export MUJOCO_GL="${MUJOCO_GL:-egl}"
W="--workers 2"
simgrasp run --policy policies/default.pt --out results/main/default $W --quiet --overwrite
rm -rf /tmp/simgrasp-baseline-default
cp -r results/main/default /tmp/simgrasp-baseline-default
simgrasp regress --policy policies/default.pt --update --baseline results/baselines/default.json \
  --trials 20 --calibrations 5 --out /tmp/simgrasp-baseline-default $W --quiet --resume
for policy in oracle pca ggcnn; do
  simgrasp regress --policy "$policy" --update --baseline "results/baselines/$policy.json" \
    --out "/tmp/simgrasp-baseline-$policy" $W --quiet --overwrite
done
for arrangement in pile packed; do
  simgrasp regress --policy policies/default.pt --update --protocol clutter \
    --arrangement "$arrangement" --trials 20 --baseline "results/baselines/clutter/$arrangement.json" \
    --out "/tmp/simgrasp-baseline-clutter-$arrangement" $W --quiet --overwrite
done
# The headline rows of the other policies: the main job (`simgrasp run`'s defaults).
for policy in pca oracle; do
  simgrasp run --policy "$policy" --out "results/main/$policy" $W --quiet --overwrite
done
