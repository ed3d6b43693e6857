#!/usr/bin/env bash
# Clutter at scale (issue 31, item 3): pca, the shipped detector, GG-CNN and the oracle on the
# identical scenes, SCENES listed per arrangement (default 110: a scene where fewer than 3
# objects come to rest is skipped, about 7 in 100, so that about 100 remain) at seeds 0, 1
# and 2 (each seed its own scene list and calibration draw), paired scene by scene by
# `compare`. Restartable: every compare resumes (each policy's finished scenes are kept; more
# SCENES extend the finished ones). The run folders under OUT hold the rows; `summary.py`
# reads a folder's compare committed under results/ where OUT has none. About 15 minutes a
# folder on 2 cores (2026-12-24); WORKERS=N to use more processes.
# Run from the repository root: bash scripts/results/clutter_scale/run.sh
set -euo pipefail
export MUJOCO_GL="${MUJOCO_GL:-egl}"
SCENES="${SCENES:-110}"
WORKERS="${WORKERS:-2}"
OUT="${OUT:-runs/clutter_scale}"
for name in packed-s0 pile-s1 packed-s1 pile-s2 packed-s2 pile-s0; do
  simgrasp compare pca default=policies/default.pt ggcnn=policies/ggcnn.pt oracle \
    --protocol clutter --arrangement "${name%-s*}" --trials "$SCENES" --seed "${name#*-s}" \
    --out "$OUT/$name" --workers "$WORKERS" --quiet --resume
done
