#!/usr/bin/env bash
# The checkpoint ladder (issue 30): the shipped detector with growing weight noise
# (make_ladder.py), ranked by compare and judged by regress.
#  1. seed 0, the main job's list (24 objects x 10 trials, 5 calibration draws): compare of
#     the shipped detector and the five rungs (results/ladder/compare-s0/compare.md).
#  2. seeds 1..10: each rung against that seed's baseline of the shipped detector (the rows
#     of results/calibration_draws/seed-S, reused with --resume, nothing re-run). The
#     equivalent rung (noise 0.002) and the smallest drop (0.1) run the full 240-trial
#     list; the two bigger drops run its first 5 trials per object (120 trials,
#     prefix_baseline.py). Noise 0.07 (level with the shipped detector at seed 0) is ranked
#     by compare, not gated.
#     Verdicts: results/ladder/regress/s<S>-<rung>.json.
#  3. gate_list.sh: the 5-point rung and the equivalent one on 480 trials (20 per object),
#     the 240-trial runs extended.
#  4. summary.py pools the rungs' paired trials over all eleven seeds -> results/ladder/ladder.md
# Restartable: every run resumes. Run from the repository root: bash scripts/results/ladder/run.sh
set -euo pipefail
export MUJOCO_GL="${MUJOCO_GL:-egl}"
RUNS=runs/ladder
OUT=results/ladder
W="--workers 2 --quiet --resume"
python scripts/results/ladder/make_ladder.py --out "$RUNS"
mkdir -p "$OUT/regress" "$RUNS/baselines"
cp "$RUNS/ladder.json" "$OUT/ladder.json"
rungs=(noise-0.002 noise-0.07 noise-0.1 noise-0.13 noise-0.16)
specs=(default=policies/default.pt)
for r in "${rungs[@]}"; do specs+=("$r=$RUNS/$r.pt"); done
simgrasp compare "${specs[@]}" --trials 10 --calibrations 5 --out "$RUNS/compare-s0" $W
cp "$RUNS/compare-s0/compare.md" "$RUNS/compare-s0/compare.json" "$RUNS/compare-s0/compare.png" "$OUT/"
regress() {  # seed rung trials [name suffix]
  local status=0
  simgrasp regress --policy "$2=$RUNS/$2.pt" --baseline "$RUNS/baselines/s$1-t$3.json" \
    --out "$RUNS/s$1/$2${4:-}" --json "$OUT/regress/s$1-$2${4:-}.json" $W || status=$?
  [ "$status" -le 1 ] || exit "$status"  # 1 is a verdict (regression), 2 an error
}
for s in 1 2 3 4 5 6 7 8 9 10; do
  [ -d "$RUNS/default-s$s" ] || cp -r "results/calibration_draws/seed-$s" "$RUNS/default-s$s"
  simgrasp regress --policy policies/default.pt --update --baseline "$RUNS/baselines/s$s-t10.json" \
    --seed "$s" --trials 10 --calibrations 5 --out "$RUNS/default-s$s" $W
  python scripts/results/ladder/prefix_baseline.py "$RUNS/baselines/s$s-t10.json" 5 \
    "$RUNS/baselines/s$s-t5.json"
  regress "$s" noise-0.002 10
  regress "$s" noise-0.1 10
  for r in noise-0.13 noise-0.16; do regress "$s" "$r" 5; done
done
# The drop of about 10 points on the full 240-trial list too (the CI gate's list).
for s in 1 2 3 4 5 6 7 8 9 10; do regress "$s" noise-0.13 10 -t10; done
# The 5-point rung and the equivalent one on a list long enough for a 5-point drop.
bash scripts/results/ladder/gate_list.sh
# The prefix baselines hold: the shipped detector run afresh on seed 1's 120-trial prefix.
simgrasp regress --policy policies/default.pt --baseline "$RUNS/baselines/s1-t5.json" \
  --out "$RUNS/s1/default-t5" --json "$OUT/regress/s1-default-t5.json" $W
python scripts/results/ladder/summary.py "$RUNS" --out "$OUT/ladder.md"
