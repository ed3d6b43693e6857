#!/usr/bin/env bash
# The detectors trained for clutter (issue 31, item 5), on the complete mixed dataset
# data/sim_clutter (10,000 images, half of them clutter; its generation.json's splits):
#  1. the shipped detector's own rectangles, the one a trial would execute and then the
#     best-scored, 5 in all, executed in every training image's scene and added to its labels
#     (`simgrasp label-detections`), so its confident mistakes are labelled where the ~20
#     random candidates of a clutter image say nothing;
#  2. the oriented-anchor detector fine-tuned from policies/default.pt on them (10 epochs, lr
#     0.001, as the shipped one and the pilot were), unlabelled object cells ignored
#     (`clutter`, the pilot's choice, fixed before any loop ran: policies/clutter.pt);
#  3. the loop at seed 3, which no choice here was tuned on: 110 pile and 110 packed scenes
#     listed (about 102 each remain once those with fewer than 3 objects at rest are skipped)
#     and the paper protocol on single objects (24 objects x 10 trials), paired;
#  4. an experiment added after step 3 had missed the targets: the same fine-tune with hard
#     negatives among all cells without a positive, as the paper trains (`negative`), ranked
#     on a development seed, 7 (40 scenes listed per arrangement), then run at seed 3;
#  5. GG-CNN trained on the same labels from scratch as policies/ggcnn.pt was (10 epochs),
#     unlabelled object pixels ignored;
#  6. every model on the held-out image-wise test images: the rectangle metric and each top-1
#     executed in its scene (`eval --simulate`);
#  7. seed 3 again with both GG-CNNs and the oracle (the ceiling of these scenes) added.
# Every step resumes: finished images, epochs, scenes and trials are kept. Hours on 2 cores.
# Run from the repository root: bash scripts/results/clutter_detector/run.sh
set -euo pipefail
export MUJOCO_GL="${MUJOCO_GL:-egl}"
DATA=data/sim_clutter
RUNS="${RUNS:-runs/clutter_detector}"
WORKERS="${WORKERS:-2}"
SEED=3
DEV_SEED=7
LABELLED="$RUNS/labelled"
TRAIN_LIST="$LABELLED/label_detections.json:images"
mkdir -p "$RUNS"

simgrasp label-detections --data "$DATA" --images "$DATA/generation.json:splits.train_images" \
  --checkpoint policies/default.pt --top 5 --out "$LABELLED" --workers "$WORKERS"

epochs_done() {  # CHECKPOINT: the epochs it completed (0 when absent)
  [ -f "$1" ] || { echo 0; return; }
  python -c "import sys, torch; print(torch.load(sys.argv[1], map_location='cpu', weights_only=False)['metadata']['epoch'])" "$1"
}
for variant in clutter:ignored clutter_negative:negative; do
  out="$RUNS/${variant%%:*}.pt"
  [ "$(epochs_done "$out")" -lt 10 ] || continue
  start=(--init policies/default.pt)
  [ -f "$out" ] && start=(--resume "$out")
  simgrasp train --data "$LABELLED/images" --images "$TRAIN_LIST" "${start[@]}" --epochs 10 \
    --lr 0.001 --unlabelled "${variant#*:}" --checkpoint-every 1 --threads "$WORKERS" --seed 0 \
    --out "$out"
done
DETECTORS=(default=policies/default.pt clutter="$RUNS/clutter.pt")
loop() {  # SEED SCENES LABEL=CHECKPOINT ...: pca and the policies on both arrangements
  local seed="$1" scenes="$2"
  shift 2
  for arrangement in pile packed; do
    simgrasp compare pca "$@" --protocol clutter --arrangement "$arrangement" --trials "$scenes" \
      --seed "$seed" --out "$RUNS/$arrangement-s$seed" --workers "$WORKERS" --quiet --resume
  done
}
loop "$SEED" 110 "${DETECTORS[@]}"
simgrasp compare "${DETECTORS[@]}" --protocol paper --trials 10 --seed "$SEED" \
  --out "$RUNS/single-s$SEED" --workers "$WORKERS" --quiet --resume
DETECTORS+=(negative="$RUNS/clutter_negative.pt")
loop "$DEV_SEED" 40 "${DETECTORS[@]}"
loop "$SEED" 110 "${DETECTORS[@]}"

if [ "$(epochs_done "$RUNS/ggcnn_clutter.pt")" -lt 10 ]; then
  start=()
  [ -f "$RUNS/ggcnn_clutter.pt" ] && start=(--resume "$RUNS/ggcnn_clutter.pt")
  simgrasp ggcnn train --data "$LABELLED/images" --images "$TRAIN_LIST" "${start[@]}" \
    --epochs 10 --unlabelled ignored --threads "$WORKERS" --seed 0 --out "$RUNS/ggcnn_clutter.pt"
fi

TEST="$DATA/generation.json:splits.image_test_images"
for model in default:policies/default.pt clutter:"$RUNS/clutter.pt" \
  negative:"$RUNS/clutter_negative.pt"; do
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

loop "$SEED" 110 "${DETECTORS[@]}" ggcnn=policies/ggcnn.pt ggcnn_clutter="$RUNS/ggcnn_clutter.pt" oracle
python scripts/results/clutter_detector/summary.py "$RUNS" results/clutter_detector
