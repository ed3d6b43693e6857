#!/usr/bin/env bash
# The ladder's gate on a longer trial list (issue 30): the 5-point rung (noise 0.1) and the
# equivalent rung (noise 0.002) against each of seeds 1..10's baseline of the shipped
# detector, on T trials per object (default 20: 480 trials, about 87 % power for a 5-point
# drop at a 5 % flip rate, where the 240-trial list has about 62 %; `simgrasp regress --plan`
# says 17 for 80 %). The 10-trial runs of run.sh are copied and extended with --resume (a
# longer trial list keeps every shorter run's trials), so only the new trials run.
# Verdicts: results/ladder/regress/s<S>-<rung>-t<T>.json. Run from the repository root,
# after run.sh: bash scripts/results/ladder/gate_list.sh [T]
set -euo pipefail
export MUJOCO_GL="${MUJOCO_GL:-egl}"
T="${1:-20}"
RUNS=runs/ladder
OUT=results/ladder
W="--workers 2 --quiet --resume"
extended() {  # the 10-trial run folder $1, copied once to $1-t$T (later extended in place)
  [ -d "$1-t$T" ] || cp -r "$1" "$1-t$T"
  echo "$1-t$T"
}
gate() {  # seed rung
  local status=0
  simgrasp regress --policy "$2=$RUNS/$2.pt" --baseline "$RUNS/baselines/s$1-t$T.json" \
    --out "$(extended "$RUNS/s$1/$2")" --json "$OUT/regress/s$1-$2-t$T.json" $W || status=$?
  [ "$status" -le 1 ] || exit "$status"  # 1 is a verdict (regression), 2 an error
}
for s in 1 2 3 4 5 6 7 8 9 10; do
  simgrasp regress --policy policies/default.pt --update --baseline "$RUNS/baselines/s$s-t$T.json" \
    --seed "$s" --trials "$T" --calibrations 5 --out "$(extended "$RUNS/default-s$s")" $W
  gate "$s" noise-0.1
done
for s in 1 2 3 4 5 6 7 8 9 10; do gate "$s" noise-0.002; done
