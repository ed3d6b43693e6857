#!/usr/bin/env bash
# The clutter regression gate on the checkpoint ladder (issue 31, item 1): the shipped detector
# and four rungs of scripts/results/ladder/make_ladder.py (the shipped weights plus noise of
# 0.002, 0.1, 0.13 and 0.16: on single objects level, -5, -10 and -16 points) paired by compare
# on 40 clutter scenes per arrangement at seeds 0, 1 and 2; summary.py judges each rung
# against the shipped detector as `regress --protocol clutter` does, on the first 20 scenes
# (the size of the CI baseline, results/baselines/clutter) and on all 40
# -> results/clutter_gate/gate.md. Restartable (every compare resumes). Run from the
# repository root: bash scripts/results/clutter_gate/run.sh
set -euo pipefail
export MUJOCO_GL="${MUJOCO_GL:-egl}"
LADDER=runs/ladder
RUNS=runs/clutter_gate
python scripts/results/ladder/make_ladder.py --out "$LADDER"
specs=(default=policies/default.pt)
for r in noise-0.002 noise-0.1 noise-0.13 noise-0.16; do specs+=("$r=$LADDER/$r.pt"); done
for seed in 0 1 2; do
  for arrangement in pile packed; do
    simgrasp compare "${specs[@]}" --protocol clutter --arrangement "$arrangement" \
      --trials 40 --seed "$seed" --out "$RUNS/$arrangement-s$seed" --workers 2 --quiet --resume
  done
done
python scripts/results/clutter_gate/summary.py "$RUNS" results/clutter_gate
