#!/usr/bin/env bash
set -euo pipefail
cd /work/main
export MUJOCO_GL=egl
S=.venv/bin/simgrasp
R=runs/ft_v5
$S run --policy $R/ft_v5.pt --trials 21 --out $R/all21 --workers 2 --quiet
$S run --objects-dir /tmp/heldout --trials 5 --policy $R/ft_v5.pt --out $R/heldout --workers 2 --quiet
$S run --policy $R/ft_v5.pt --protocol ideal --out $R/ideal --workers 2 --quiet
echo MORE DONE
