"""The ladder's evidence, from the runs of run.sh: ``ladder.md``.

- Order: the success of every rung gated at all seeds on the trials they all ran (trials
  0-4 of each object, seeds 0-10: 1,320 paired trials each), with an exact McNemar test
  between neighbours on those pairs; and seed 0's main job (240 trials, every rung) alone.
- The gate: for each rung and seed 1-10, regress's verdict against that seed's baseline of
  the shipped detector, the trials it needed, and how many seeds flagged it (on each trial
  list it ran: run.sh's, and gate_list.sh's longer one).

    python scripts/results/ladder/summary.py runs/ladder --out results/ladder/ladder.md
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from simgrasp.analysis.draws import read_run
from simgrasp.analysis.stats import mcnemar_exact

SEEDS = range(1, 11)
PREFIX = 5  # trials per object that every rung ran at every seed


def outcomes(folder: Path, seed: int) -> dict[tuple[int, str, int], bool]:
    """``(seed, object, trial) -> success`` of a run folder's rows with trial < PREFIX."""
    return {
        (seed, r.object, r.trial): bool(r.success) for r in read_run(folder) if r.trial < PREFIX
    }


def pct(successes: int, trials: int) -> str:
    return f"{successes} / {trials} ({100 * successes / trials:.1f} %)"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", type=Path)
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()
    ladder = json.loads((args.runs / "ladder.json").read_text())
    rungs = [Path(r["file"]).stem for r in ladder["rungs"]]
    noise = {Path(r["file"]).stem: r["noise"] for r in ladder["rungs"]}
    gated = [r for r in rungs if all((args.runs / f"s{s}" / r).is_dir() for s in SEEDS)]
    labels = ["default", *gated]  # those that ran at every seed
    pooled: dict[str, dict] = {label: {} for label in labels}
    for label in labels:
        pooled[label] |= outcomes(args.runs / "compare-s0" / label, 0)
    for seed in SEEDS:
        pooled["default"] |= outcomes(args.runs / f"default-s{seed}", seed)
        for rung in gated:
            pooled[rung] |= outcomes(args.runs / f"s{seed}" / rung, seed)
    keys = set(pooled["default"])
    assert all(set(p) == keys for p in pooled.values()), "rungs ran different trials"
    compare = json.loads((args.runs / "compare-s0" / "compare.json").read_text())
    lines = [
        "# The checkpoint ladder: does the benchmark order checkpoints of known quality?",
        "",
        "The shipped detector and five rungs: its weights plus Gaussian noise of the stated",
        "size (a fraction of each weight tensor's standard deviation) along one fixed random",
        "direction (`scripts/results/ladder/make_ladder.py`, sha256 in `ladder.json`). Made by",
        "`bash scripts/results/ladder/run.sh`.",
        "",
        f"## Order: seeds 0-{max(SEEDS)}, trials 0-{PREFIX - 1} of each object "
        f"({len(keys)} paired trials per checkpoint)",
        "",
        "| checkpoint | noise | success | only this | only the next | McNemar p (with the next) |",
        "|---|---|---|---|---|---|",
    ]
    for i, label in enumerate(labels):
        wins = sum(pooled[label].values())
        cells = [label, f"{noise.get(label, 0):g}", pct(wins, len(keys))]
        if i + 1 < len(labels):
            nxt = pooled[labels[i + 1]]
            only_this = sum(pooled[label][k] and not nxt[k] for k in keys)
            only_next = sum(nxt[k] and not pooled[label][k] for k in keys)
            cells += [str(only_this), str(only_next), f"{mcnemar_exact(only_this, only_next):.2g}"]
        else:
            cells += ["", "", ""]
        lines.append("| " + " | ".join(cells) + " |")
    lines += [
        "",
        "## Order: seed 0, the main job (240 trials, `compare-s0/compare.md`)",
        "",
        "| checkpoint | success | McNemar p (with the next) |",
        "|---|---|---|",
    ]
    pairs = {(pair["a"], pair["b"]): pair["p_value"] for pair in compare["pairs"]}
    ranked = ["default", *rungs]
    for label, nxt in zip(ranked, [*ranked[1:], None], strict=True):
        rate = compare["policies"][label]
        p_next = f"{pairs[(label, nxt)]:.2g}" if nxt else ""
        lines.append(f"| {label} | {pct(rate['successes'], rate['trials'])} | {p_next} |")
    lines += [
        "",
        "## The gate: regress against each seed's baseline of the shipped detector (seeds 1-10)",
        "",
        "| checkpoint | trials per seed | flagged (exit 1) | mean change [points] | "
        "lost : gained, mean (% of trials) | p-values |",
        "|---|---|---|---|---|---|",
    ]
    for rung in rungs:
        # the rung's own list, the 240-trial list where run too, gate_list.sh's 480
        for suffix in ("", "-t10", "-t20"):
            verdicts = [
                json.loads(path.read_text())
                for seed in SEEDS
                if (path := args.out.parent / "regress" / f"s{seed}-{rung}{suffix}.json").is_file()
            ]
            if not verdicts:
                continue
            flagged = sum(not v["passed"] for v in verdicts)
            change = sum(v["change"] for v in verdicts) / len(verdicts)
            p_values = " ".join(f"{v['p_value']:.2g}" for v in verdicts)
            trials = verdicts[0]["trials"]
            lost, gained = (
                sum(v[k] for v in verdicts) / len(verdicts) for k in ("losses", "gains")
            )
            shares = f"{100 * lost / trials:.1f} : {100 * gained / trials:.1f}"
            flips = f"{lost:.1f} : {gained:.1f} ({shares})"
            lines.append(
                f"| {rung} | {trials} | {flagged} of {len(verdicts)} | {100 * change:+.1f} | "
                f"{flips} | {p_values} |"
            )
    check = args.out.parent / "regress" / "s1-default-t5.json"
    if check.is_file():
        v = json.loads(check.read_text())
        lines += [
            "",
            f"The prefix baselines hold: the shipped detector run afresh on seed 1's first "
            f"{PREFIX} trials per object lost {v['losses']} and gained {v['gains']} of "
            f"{v['trials']} against the baseline taken from the 240-trial run.",
        ]
    args.out.write_text("\n".join(lines) + "\n")
    print(args.out.read_text(), end="")


if __name__ == "__main__":
    main()
