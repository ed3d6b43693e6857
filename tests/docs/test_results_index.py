"""results/README.md is the generated index of what results/ holds, and results/ stays small."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
#: What the committed records may weigh: runs and checkpoints the documents no longer cite
#: leave the tree (git history keeps them).
RESULTS_LIMIT_MB = 25


def test_the_results_index_is_current() -> None:
    done = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "results_index.py"), "--check"],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr


def test_results_stays_under_its_limit() -> None:
    size = sum(p.stat().st_size for p in (ROOT / "results").rglob("*") if p.is_file())
    assert size / 2**20 <= RESULTS_LIMIT_MB
