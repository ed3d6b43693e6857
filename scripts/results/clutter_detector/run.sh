#!/usr/bin/env bash
# The detectors trained for clutter (issue 31, item 5), on the complete mixed dataset
# data/sim_clutter (10,000 images, half of them clutter; its generation.json's splits):
#  1. the shipped detector's own rectangles, the one a trial would execute and then the
#     best-scored, 5 in all, executed in every training image's scene and added to its labels
#     (`simgrasp label-detections`), so its confident mistakes are labelled where the ~20
#     random candidates of a clutter image say nothing;
#  2. the oriented-anchor detector fine-tuned from policies/default.pt on them (10 epochs, lr
#     0.001, as the shipped one and the pilot were), unlabelled object cells ignored;
#  3. GG-CNN trained on them from scratch as policies/ggcnn.pt was (10 epochs), unlabelled
#     object pixels ignored;
#  4. both, and the shipped ones, on the held-out image-wise test images: the rectangle metric
#     and each top-1 executed in its scene (`eval --simulate`);
#  5. the loop at seed 3, which no choice here was tuned on: 110 pile and 110 packed scenes
#     listed (about 102 each remain once those with fewer than 3 objects at rest are skipped)
#     (pca, the shipped detectors, the new ones and the oracle on identical scenes), and the
#     paper protocol on single objects (24 objects x 10 trials), shipped against new, paired.
# Step 5's runs that the issue's targets need (pca, the shipped and the new detector) come right
# after step 2. Every step resumes: finished images, epochs, scenes and trials are kept. Hours
# on 2 cores.
# Run from the repository root: bash scripts/results/clutter_detector/run.sh
set -euo pipefail
export MUJOCO_GL="${MUJOCO_GL:-egl}"
DATA=data/sim_clutter
RUNS="${RUNS:-runs/clutter_detector}"
WORKERS="${WORKERS:-2}"
SEED=3
LABELLED="$RUNS/labelled"
TRAIN_LIST="$LABELLED/label_detections.json:images"
mkdir -p "$RUNS"

simgrasp label-detections --data "$DATA" --images "$DATA/generation.json:splits.train_images" \
  --checkpoint policies/default.pt --top 5 --out "$LABELLED" --workers "$WORKERS"

epochs_done() {  # CHECKPOINT: the epochs it completed (0 when absent)
  [ -f "$1" ] || { echo 0; return; }
  python -c "import sys, torch; print(torch.load(sys.argv[1], map_location='cpu', weights_only=False)['metadata']['epoch'])" "$1"
}
if [ "$(epochs_done "$RUNS/clutter.pt")" -lt 10 ]; then
  start=(--init policies/default.pt)
  [ -f "$RUNS/clutter.pt" ] && start=(--resume "$RUNS/clutter.pt")
  simgrasp train --data "$LABELLED/images" --images "$TRAIN_LIST" "${start[@]}" --epochs 10 \
    --lr 0.001 --unlabelled ignored --checkpoint-every 1 --threads "$WORKERS" --seed 0 \
    --out "$RUNS/clutter.pt"
fi
# The issue's targets first (pca, shipped and new detector), so that they are measured before
# GG-CNN is trained; the five-policy comparison below resumes these three runs.
loop_s3() {  # LABEL=CHECKPOINT ...: the seed-3 scenes of both arrangements
  for arrangement in pile packed; do
    simgrasp compare pca "$@" --protocol clutter --arrangement "$arrangement" --trials 110 \
      --seed "$SEED" --out "$RUNS/$arrangement-s$SEED" --workers "$WORKERS" --quiet --resume
  done
}
loop_s3 default=policies/default.pt clutter="$RUNS/clutter.pt"
simgrasp compare default=policies/default.pt clutter="$RUNS/clutter.pt" --protocol paper \
  --trials 10 --seed "$SEED" --out "$RUNS/single-s$SEED" --workers "$WORKERS" --quiet --resume

if [ "$(epochs_done "$RUNS/ggcnn_clutter.pt")" -lt 10 ]; then
  start=()
  [ -f "$RUNS/ggcnn_clutter.pt" ] && start=(--resume "$RUNS/ggcnn_clutter.pt")
  simgrasp ggcnn train --data "$LABELLED/images" --images "$TRAIN_LIST" "${start[@]}" \
    --epochs 10 --unlabelled ignored --threads "$WORKERS" --seed 0 --out "$RUNS/ggcnn_clutter.pt"
fi

TEST="$DATA/generation.json:splits.image_test_images"
for model in default:policies/default.pt clutter:"$RUNS/clutter.pt"; do
  label="${model%%:*}" checkpoint="${model#*:}"
  [ -f "$RUNS/heldout_$label.json" ] || simgrasp eval --data "$DATA/images" --images "$TEST" \
    --checkpoint "$checkpoint" --simulate "$DATA" --workers "$WORKERS" \
    --rows "$RUNS/heldout_$label.rows.jsonl" --json "$RUNS/heldout_$label.json"
done
for model in ggcnn:policies/ggcnn.pt ggcnn_clutter:"$RUNS/ggcnn_clutter.pt"; do
  label="${model%%:*}" checkpoint="${model#*:}"
  [ -f "$RUNS/heldout_$label.json" ] || simgrasp ggcnn eval --data "$DATA/images" --simulate "$DATA" \
    --images "$TEST" --checkpoint "$checkpoint" --workers "$WORKERS" \
    --rows "$RUNS/heldout_$label.rows.jsonl" --json "$RUNS/heldout_$label.json"
done

# The oracle last: the ceiling of these scenes (what a target over pca asks for).
loop_s3 default=policies/default.pt clutter="$RUNS/clutter.pt" ggcnn=policies/ggcnn.pt \
  ggcnn_clutter="$RUNS/ggcnn_clutter.pt" oracle
python scripts/results/clutter_detector/summary.py "$RUNS" results/clutter_detector
