"""The paired comparison the documents quote, recomputed from the committed run folders.

``results/comparisons/hole_lifting_glass_star.md``: the shipped detector under `paper` after
hole lifting (results/hole_lifting/run.sh), the glass counted as the paper counts it (its
`glass*` row, the RGB model on the same glass trials), against pca and oracle. The folders
ran the identical trial list (same objects, seeds and protocol), so their rows pair trial by
trial; this prints and writes what ``simgrasp compare`` would have (per-category Wilson
intervals, an exact McNemar test per pair, the smallest detectable difference) without
running anything again. The other comparisons it wrote left the tree with the runs they
paired after 673a4d1 (``git show 673a4d1:results/comparisons/NAME.md``).

Usage (from the repository root, seconds):

    python scripts/results/comparisons/compare_committed_runs.py [--out DIR]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from simgrasp.analysis.compare import compare_runs, format_comparison
from simgrasp.analysis.record import TrialRecord
from simgrasp.analysis.report import read_trials

OUT = Path("results/comparisons")
HOLE = Path("results/hole_lifting")
NAME = "hole_lifting_glass_star"
SCOPE = "all objects (paper), the glass by the RGB model (the paper's glass*)"


def with_glass_star(folder: Path, star: Path) -> list[TrialRecord]:
    """The rows of ``folder`` with the glass's replaced by those of the glass* run ``star``
    (the same trials): the paper's way of counting its robot table, the RGD model on every
    object but the glass and the RGB model (its `glass*` row) on the glass."""
    rows = [row for row in read_trials(folder) if row.object != "glass"]
    return rows + read_trials(star)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=OUT, help=f"folder to write {NAME}.md in")
    out = parser.parse_args().out
    trials = {
        "default + glass* (RGB)": with_glass_star(
            HOLE / "paper/default", HOLE / "glass_star/paper"
        ),
        "pca": read_trials(HOLE / "paper/pca"),
        "oracle": read_trials(HOLE / "paper/oracle"),
    }
    text = format_comparison(compare_runs(trials, SCOPE))
    (out / f"{NAME}.md").write_text(text)
    print(f"## {SCOPE}\n\n{text}")


if __name__ == "__main__":
    main()
