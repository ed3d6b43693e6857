#!/usr/bin/env bash
# Does a held-out metric rank detectors as the closed loop does? Every committed RGD checkpoint
# of the oriented-anchor detector that has a `paper` run (240 trials) is scored on the same
# 307 object-wise held-out images (sim_v5's object-wise test split, images.json; all of them
# in sim_v5_13500, whose scenes reproduce sim_v5's: the shipped checkpoint's 307 executions
# match results/label_physics/ft_v5/rows_shipped_object.jsonl one for one) twice over: the
# rectangle metric's top-1 (J > 0.25, under 30 deg) and its top-1 executed in the image's
# scene (`eval --simulate`). table.py then ranks both against the `paper` successes.
# images.json, the eval_/rows_ files, the checkpoints and `paper` runs and the label_physics
# rows left the tree after 673a4d1: git show 673a4d1:results/metric_vs_loop/images.json (and
# so on).
#
#   results/metric_vs_loop/run.sh      # about 40 s a checkpoint on 2 cores
set -euo pipefail
cd "$(git -C "$(dirname "$0")" rev-parse --show-toplevel)"
export MUJOCO_GL=egl
D=data/sim_v5_13500
H=results/metric_vs_loop
grep -q '"totals"' $D/generation.json || { echo "$D is not finished: resume its dataset command" >&2; exit 2; }
.venv/bin/python scripts/$H/table.py --list | while read -r name checkpoint; do
  [ -f $H/rows_$name.jsonl ] && continue
  .venv/bin/simgrasp eval --data $D/images --checkpoint "$checkpoint" --images $H/images.json \
    --simulate $D --workers 2 --threads 1 --json $H/eval_$name.json --rows $H/rows_$name.jsonl
done
.venv/bin/python scripts/$H/table.py --out $H/table.md
