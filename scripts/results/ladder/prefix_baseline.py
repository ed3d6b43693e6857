"""A baseline of the first trials of a longer baseline's list, without running anything.

The trial list ``objects x T, seed S, K calibration draws`` is a prefix of the list with more
trials per object: trial ``t`` of an object has the same derived seed (pose) and the same draw
(``t mod K``) in both (:func:`simgrasp.bench.runner.trial_list`), and the simulator is
deterministic per trial, so the outcomes of trials ``t < T`` are the shorter list's outcomes.
(``run.sh`` checks this once by running one such list afresh.)

    python scripts/results/ladder/prefix_baseline.py LONG.json T OUT.json
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

from simgrasp.analysis.regression import Baseline, read_baseline, write_baseline


def prefix(baseline: Baseline, trials: int) -> Baseline:
    """``baseline`` restricted to trials ``0 .. trials-1`` of each object."""
    if not baseline.spec.calibrations <= trials <= baseline.spec.trials:
        raise SystemExit(
            f"a prefix needs {baseline.spec.calibrations} <= T <= {baseline.spec.trials}"
        )
    outcomes = {key: ok for key, ok in baseline.outcomes.items() if key[1] < trials}
    return replace(baseline, spec=replace(baseline.spec, trials=trials), outcomes=outcomes)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("baseline", type=Path)
    parser.add_argument("trials", type=int)
    parser.add_argument("out", type=Path)
    args = parser.parse_args()
    write_baseline(args.out, prefix(read_baseline(args.baseline), args.trials))


if __name__ == "__main__":
    main()
