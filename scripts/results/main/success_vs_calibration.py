"""Success against the calibration's workspace error, every draw of the given runs (runs of
several calibration draws: their ``draws.json``).

    python scripts/results/main/success_vs_calibration.py results/main/default \
        results/main/pca --out results/main/success_vs_calibration.png
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from simgrasp.analysis.draws import DRAWS_FILE
from simgrasp.analysis.plots import plot_success_against_calibration


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", type=Path, nargs="+", help="run folders with a draws.json")
    parser.add_argument("--out", type=Path, required=True, help="the PNG to write")
    args = parser.parse_args()
    runs = {run.name: json.loads((run / DRAWS_FILE).read_text()) for run in args.runs}
    print(plot_success_against_calibration(runs, args.out))


if __name__ == "__main__":
    main()
