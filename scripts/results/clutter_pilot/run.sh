#!/usr/bin/env bash
# Pilot fine-tunes on the mixed clutter dataset (issue 31, item 5), before it is complete: the
# shipped detector fine-tuned (10 epochs, lr 0.001, as its own fine-tune) on the training images
# of data/sim_clutter finished at the time (results/clutter_pilot/splits.json lists them), with
# the paper's hard negative mining (paper.pt), with unlabelled object anchors ignored
# (ignored.pt), and on the one-object images only (single.pt); their top-1 scores on the
# held-out images (scores.md), and the two clutter ones in the loop on the pile scenes of
# seed 0 (`ignored` also on the packed ones), paired with the runs at scale's pca and shipped
# detector (copied from runs/clutter_scale/<arrangement>-s0). Run from the repository root after
#   python scripts/results/clutter_pilot/splits.py data/sim_clutter 10000 results/clutter_pilot/splits.json
# (made once; rerun, it lists the images done by then): bash scripts/results/clutter_pilot/run.sh
set -euo pipefail
export MUJOCO_GL="${MUJOCO_GL:-egl}"
DATA=data/sim_clutter
RUNS=runs/clutter_pilot
SPLITS=results/clutter_pilot/splits.json
mkdir -p "$RUNS"
train() {  # OUT LIST [options]
  local out="$1" list="$2"; shift 2
  [ -f "$RUNS/$out" ] || simgrasp train --data "$DATA/images" --images "$SPLITS:splits.$list" \
    --init policies/default.pt --epochs 10 --lr 0.001 --threads 2 --seed 0 --out "$RUNS/$out" "$@"
}
train paper.pt train_images
train ignored.pt train_images --unlabelled ignored
train single.pt single_train_images
python scripts/results/clutter_pilot/scores.py "$DATA/images" "$SPLITS:splits.image_test_images" \
  shipped=policies/default.pt paper="$RUNS/paper.pt" ignored="$RUNS/ignored.pt" \
  single="$RUNS/single.pt" > results/clutter_pilot/scores.md
# the loop: pile with both clutter fine-tunes, packed with `ignored` only
for arrangement in pile packed; do
  mkdir -p "$RUNS/$arrangement-s0"
  for label in pca default; do
    [ -d "$RUNS/$arrangement-s0/$label" ] \
      || cp -r "runs/clutter_scale/$arrangement-s0/$label" "$RUNS/$arrangement-s0/"
  done
done
simgrasp compare pca default=policies/default.pt paper="$RUNS/paper.pt" \
  ignored="$RUNS/ignored.pt" --protocol clutter --arrangement pile --trials 100 --seed 0 \
  --out "$RUNS/pile-s0" --workers 2 --quiet --resume
simgrasp compare pca default=policies/default.pt ignored="$RUNS/ignored.pt" --protocol clutter \
  --arrangement packed --trials 100 --seed 0 --out "$RUNS/packed-s0" --workers 2 --quiet --resume
for run in pile/paper pile/ignored packed/ignored; do
  arrangement="${run%/*}" label="${run#*/}"
  mkdir -p "results/clutter_pilot/$run"
  cp "$RUNS/$arrangement-s0/compare.md" "$RUNS/$arrangement-s0/compare.json" \
    "results/clutter_pilot/$arrangement/"
  cp "$RUNS/$arrangement-s0/$label/table.md" "$RUNS/$arrangement-s0/$label/summary.json" \
    "results/clutter_pilot/$run/"
done
