#!/usr/bin/env bash
# A transparent object of a user's own (--objects-dir with objects.json): a 6 x 12 cm
# cylinder marked glass and transparent, 10 trials under `paper` by the oracle, to show it
# returns no Kinect-like depth and is read over its depth hole (README, "Your own meshes").
#
#   results/user_transparent/run.sh   # about a minute on the 2-core Xeon
set -euo pipefail
cd "$(git -C "$(dirname "$0")" rev-parse --show-toplevel)"
export MUJOCO_GL=egl
H=results/user_transparent
SCRATCH=$(mktemp -d)
mkdir "$SCRATCH/meshes"
.venv/bin/python - "$SCRATCH/meshes" <<'PY'
import json, sys
from pathlib import Path

import trimesh

folder = Path(sys.argv[1])
trimesh.creation.cylinder(radius=0.03, height=0.12, sections=48).export(folder / "bottle.obj")
(folder / "objects.json").write_text(json.dumps({"bottle": {"material": "glass", "transparent": True}}))
PY
.venv/bin/simgrasp run --objects-dir "$SCRATCH/meshes" --trials 10 --seed 0 --policy oracle \
  --out $H/oracle --quiet --resume
rm -rf "$SCRATCH"
