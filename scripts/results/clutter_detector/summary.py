"""The detectors trained for clutter (issue 31, item 5): the figures of ``run.sh``'s runs,
and the files they come from copied beside them.

From RUNS (``runs/clutter_detector``): the labels the shipped detector's rectangles added
(``labelled/label_detections.json``), each training log, the held-out scores
(``heldout_<label>.json``), the loop at seed 3 in piles and packed scenes
(``<arrangement>-s3``: ``compare.json`` paired by scene) and on single objects
(``single-s3``: the paper protocol, paired by trial). Into OUT (``results/clutter_detector``):
``summary.md`` and ``summary.json``, and every file a figure comes from. The figures are read
from OUT after RUNS's files are copied there, so a summary made after the run folders are gone
reads the committed copies. A ``compare_<name>.json`` beside a ``compare.json`` is an earlier
compare of the same scenes with other policies (``compare`` writes its ``compare.json`` for the
policies it was given): its policies and pairs join the summary. The issue's targets
are checked as stated: in each arrangement the clutter-trained detector clears at least
15 points more than pca per scene with a paired Wilcoxon p below 0.01 over at least 100
scenes, and on single objects it is not significantly below the shipped detector (the
paired sign test on the trials where only one of the two succeeded, p >= 0.05 or more
successes).

    python scripts/results/clutter_detector/summary.py \
        runs/clutter_detector results/clutter_detector
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

from simgrasp.analysis.clutter_compare import find_pair

SEED = 3
#: The development seed the hard-negative experiment was ranked on (run.sh, step 4).
DEV_SEED = 7
ARRANGEMENTS = ("pile", "packed")
NAMES = {
    "pca": "pca",
    "default": "shipped detector",
    "clutter": "clutter-trained detector",
    "negative": "clutter-trained, hard negatives",
    "ggcnn": "GG-CNN",
    "ggcnn_clutter": "clutter-trained GG-CNN",
    "oracle": "oracle",
}
#: (a, b) pairs reported for each arrangement, the target's first.
PAIRS = (
    ("clutter", "pca"),
    ("clutter", "default"),
    ("default", "pca"),
    ("negative", "pca"),
    ("negative", "default"),
    ("negative", "clutter"),
    ("ggcnn_clutter", "pca"),
    ("ggcnn_clutter", "ggcnn"),
    ("oracle", "pca"),
)
TARGET_POINTS, TARGET_P, TARGET_SCENES, SINGLE_ALPHA = 15.0, 0.01, 100, 0.05
CHECKPOINTS = {
    "clutter": "clutter.log.jsonl",
    "negative": "clutter_negative.log.jsonl",
    "ggcnn_clutter": "ggcnn_clutter.log.jsonl",
}
#: Epochs each training of run.sh runs.
EPOCHS = 10
#: The models scored on the held-out images.
HELDOUT = ("default", "clutter", "negative", "ggcnn", "ggcnn_clutter")


def _read(path: Path) -> dict:
    return json.loads(path.read_text())


def _copy(source: Path, target: Path) -> None:
    target.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(source, target)


def training_row(log: Path) -> dict:
    """Steps, epochs, the first and last epoch's mean loss and the logged minutes of a
    training log: the oriented-anchor detector's (a line per step, ``step_ms``) or GG-CNN's
    (a line per epoch, its mean ``loss`` and ``epoch_s``)."""
    lines = [json.loads(line) for line in log.read_text().splitlines()]
    if "step_ms" in lines[0]:
        by_epoch: dict[int, list[float]] = {}
        for line in lines:
            by_epoch.setdefault(line["epoch"], []).append(line["loss"])
        losses = [sum(v) / len(v) for _, v in sorted(by_epoch.items())]
        minutes = sum(line["step_ms"] for line in lines) / 60000
        steps = len(lines)
    else:
        losses = [line["loss"] for line in lines]
        minutes = sum(line["epoch_s"] for line in lines) / 60
        steps = lines[-1]["step"]
    return {
        "steps": steps,
        "epochs": len(losses),
        "first_epoch_loss": round(losses[0], 4),
        "last_epoch_loss": round(losses[-1], 4),
        "logged_minutes": round(minutes, 1),
    }


def heldout_row(record: dict) -> dict:
    """The rectangle metric's accuracy (Jaccard > 0.25, angle < 30 deg) and how many top-1
    rectangles held when executed in their scenes."""
    simulated = record["simulated"]
    return {
        "images": record["images"],
        "rectangle_accuracy": record["tables"]["jaccard"]["0.25"],
        "top1_held": simulated["held"],
        "simulated_images": simulated["images"],
    }


def merged_comparison(folder: Path) -> dict:
    """``folder/compare.json`` with the policies and pairs of the ``compare_<name>.json``
    beside it (compares of the same scenes with other policies).

    Raises:
        ValueError: they did not pair the same scenes.
    """
    parts = [_read(folder / "compare.json")]
    parts += [_read(path) for path in sorted(folder.glob("compare_*.json"))]
    for part in parts[1:]:
        shared = set(part["policies"]) & set(parts[0]["policies"])
        same = part["scenes"] == parts[0]["scenes"] and all(
            {s: o[p]["on_table"] for s, o in part["per_scene"].items()}
            == {s: o[p]["on_table"] for s, o in parts[0]["per_scene"].items()}
            for p in shared
        )
        if not same:
            raise ValueError(f"the compares in {folder} did not pair the same scenes")
    policies: dict = {}
    pairs = []
    for part in parts:
        policies.update({k: v for k, v in part["policies"].items() if k not in policies})
        pairs += part["pairs"]
    return {**parts[0], "policies": policies, "pairs": pairs}


def clutter_rows(comparison: dict) -> dict:
    """Each policy's rates and the :data:`PAIRS` of one arrangement's comparison, with the
    target's verdict."""
    present = set(comparison["policies"])
    pairs = [find_pair(comparison, a, b) for a, b in PAIRS if {a, b} <= present]
    target = pairs[0]
    return {
        "scenes": comparison["scenes"],
        "policies": comparison["policies"],
        "pairs": pairs,
        "target_met": bool(
            target["mean_difference_percent_cleared"] >= TARGET_POINTS
            and target["wilcoxon_p"] < TARGET_P
            and comparison["scenes"] >= TARGET_SCENES
        ),
    }


def single_rows(comparison: dict) -> dict:
    """The paper protocol's comparison of the shipped and the clutter-trained detector, with
    the verdict 'not significantly lower'."""
    pair = next(p for p in comparison["pairs"] if {p["a"], p["b"]} == {"default", "clutter"})
    only = {pair["a"]: pair["only_a_succeeded"], pair["b"]: pair["only_b_succeeded"]}
    lower = only["clutter"] < only["default"] and pair["p_value"] < SINGLE_ALPHA
    return {
        "trials": comparison["trials"],
        "policies": {k: comparison["policies"][k] for k in ("default", "clutter")},
        "only_default_succeeded": only["default"],
        "only_clutter_succeeded": only["clutter"],
        "p_value": pair["p_value"],
        "target_met": not lower,
    }


def _policy_line(name: str, rates: dict) -> str:
    return (
        f"| {NAMES[name]} | {rates['successes']} / {rates['attempts']} "
        f"({100 * rates['success_rate']:.1f} %) | {rates['cleared']} / {rates['objects']} "
        f"({rates['percent_cleared']:.1f} %) |"
    )


def _pair_line(pair: dict) -> str:
    low, high = pair["bootstrap95"]
    return (
        f"| {NAMES[pair['a']]} − {NAMES[pair['b']]} | "
        f"{pair['mean_difference_percent_cleared']:+.1f} [{low:+.1f}, {high:+.1f}] | "
        f"{pair['scenes_a_cleared_more']} : {pair['scenes_b_cleared_more']} | "
        f"p = {pair['wilcoxon_p']:.2g} |"
    )


def not_yet_run(logs: dict, training: dict, heldout: dict, clutter: dict) -> list[str]:
    """What ``run.sh`` has still to make (its steps resume): the training logs,
    held-out scores and policies of a clutter comparison that are absent. The targets need
    only the comparisons with pca and the shipped detector; a summary made before the rest
    exists says what is missing."""
    missing = [f"training of {NAMES[n]}" for n in CHECKPOINTS if n not in logs]
    missing += [
        f"training of {NAMES[n]} ({row['epochs']} of {EPOCHS} epochs done)"
        for n, row in training.items()
        if row["epochs"] < EPOCHS
    ]
    missing += [f"held-out scores of {NAMES[n]}" for n in HELDOUT if n not in heldout]
    for arrangement, rows in clutter.items():
        missing += [f"{NAMES[n]} in {arrangement}" for n in NAMES if n not in rows["policies"]]
    return missing


def _arrangement_lines(arrangement: str, seed: int, rows: dict) -> list[str]:
    """One arrangement's comparison at one seed: each policy's rates, then the pairs."""
    folder = f"{arrangement}-s{seed}"
    return [
        "",
        f"## {arrangement}, seed {seed}: {rows['scenes']} scenes ([compare]({folder}/compare.md))",
        "",
        "| policy | success per attempt | objects cleared |",
        "|---|---|---|",
        *(_policy_line(name, rates) for name, rates in rows["policies"].items()),
        "",
        "| pair (a − b) | points cleared per scene [95 % bootstrap] "
        "| scenes a : b cleared more | Wilcoxon p |",
        "|---|---|---|---|",
        *(_pair_line(pair) for pair in rows["pairs"]),
    ]


def summary_lines(record: dict, command: str) -> list[str]:
    """``summary.md`` of ``record`` (``summary.json``)."""
    lines = ["# The detectors trained for clutter", "", f"Made by `{command}`.", ""]
    labels = record["labels"]
    lines += [
        "## Labels the shipped detector's rectangles added "
        "([label_detections.json](label_detections.json))",
        "",
        "| images | images | executed | held | the selection's pick held |",
        "|---|---|---|---|---|",
    ]
    for part in ("one_object", "clutter"):
        t = labels[part]
        lines.append(
            f"| {part.replace('_', '-')} | {t['images']} | {t['detections']} | {t['held']} | "
            f"{t['selected_held']} / {t['selected']} |"
        )
    lines += [
        "",
        "## Training",
        "",
        "| checkpoint | steps | epochs | mean loss, first → last epoch | logged minutes |",
        "|---|---|---|---|---|",
    ]
    for name, row in record["training"].items():
        lines.append(
            f"| {NAMES[name]} ([log]({CHECKPOINTS[name]})) | {row['steps']} | {row['epochs']} | "
            f"{row['first_epoch_loss']} → {row['last_epoch_loss']} | {row['logged_minutes']} |"
        )
    if record["heldout"]:
        lines += [
            "",
            "## Held-out images (image-wise test split)",
            "",
            "| model | rectangle metric | top-1 held in its scene |",
            "|---|---|---|",
        ]
    for name, row in record["heldout"].items():
        lines.append(
            f"| {NAMES[name]} ([scores](heldout_{name}.json)) | "
            f"{100 * row['rectangle_accuracy']:.1f} % of {row['images']} | "
            f"{row['top1_held']} / {row['simulated_images']} |"
        )
    for arrangement, rows in record["clutter"].items():
        lines += _arrangement_lines(arrangement, SEED, rows)
        lines += [
            "",
            f"Target (≥ {TARGET_POINTS:+.0f} points over pca, p < {TARGET_P}, ≥ {TARGET_SCENES} "
            f"scenes): {'met' if rows['target_met'] else 'not met'}.",
        ]
    for arrangement, rows in record["development"].items():
        lines += _arrangement_lines(arrangement, DEV_SEED, rows)
    single = record["single"]
    lines += [
        "",
        f"## Single objects, the paper protocol, seed {SEED}: {single['trials']} trials "
        f"([compare](single-s{SEED}/compare.md))",
        "",
        "| policy | successes |",
        "|---|---|",
        *(
            f"| {NAMES[k]} | {v['successes']} / {v['trials']} |"
            for k, v in single["policies"].items()
        ),
        "",
        f"Only the shipped detector succeeded in {single['only_default_succeeded']} trials, only "
        f"the clutter-trained one in {single['only_clutter_succeeded']} (p = "
        f"{single['p_value']:.2g}); not significantly lower: "
        f"{'yes' if single['target_met'] else 'no'}.",
        "",
        f"Both targets: {'met' if record['ships_as_default'] else 'not met'}.",
        "",
    ]
    if record["not_yet_run"]:
        lines += [f"Not yet run (`run.sh` resumes): {', '.join(record['not_yet_run'])}.", ""]
    return lines


def copy_runs(runs: Path, out: Path) -> None:
    """Copy into ``out`` every file of ``runs`` a figure comes from (those that exist)."""
    sources = {runs / "labelled" / "label_detections.json": out / "label_detections.json"}
    sources.update({runs / log: out / log for log in CHECKPOINTS.values()})
    sources.update({runs / f"heldout_{n}.json": out / f"heldout_{n}.json" for n in HELDOUT})
    for folder in (f for f in runs.glob("*-s*") if f.is_dir()):
        sources.update({folder / n: out / folder.name / n for n in ("compare.json", "compare.md")})
        for policy in (p for p in folder.iterdir() if (p / "summary.json").is_file()):
            for name in ("summary.json", "table.md"):
                sources[policy / name] = out / folder.name / policy.name / name
    for source, target in sources.items():
        if source.is_file():
            _copy(source, target)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", type=Path)
    parser.add_argument("out", type=Path)
    args = parser.parse_args()
    out = args.out
    if args.runs.is_dir():
        copy_runs(args.runs, out)
    logs = {name: log for name, log in CHECKPOINTS.items() if (out / log).is_file()}
    heldout = {
        name: heldout_row(_read(out / f"heldout_{name}.json"))
        for name in HELDOUT
        if (out / f"heldout_{name}.json").is_file()
    }
    development = [a for a in ARRANGEMENTS if (out / f"{a}-s{DEV_SEED}").is_dir()]
    training = {name: training_row(out / log) for name, log in logs.items()}
    clutter = {a: clutter_rows(merged_comparison(out / f"{a}-s{SEED}")) for a in ARRANGEMENTS}
    single = single_rows(_read(out / f"single-s{SEED}" / "compare.json"))
    record = {
        "labels": _read(out / "label_detections.json")["totals"],
        "training": training,
        "heldout": heldout,
        "clutter": clutter,
        "single": single,
        "development": {
            a: clutter_rows(merged_comparison(out / f"{a}-s{DEV_SEED}")) for a in development
        },
        "ships_as_default": all(r["target_met"] for r in clutter.values()) and single["target_met"],
        "not_yet_run": not_yet_run(logs, training, heldout, clutter),
    }
    command = "python scripts/results/clutter_detector/summary.py " + " ".join(sys.argv[1:])
    (out / "summary.json").write_text(json.dumps(record, indent=1) + "\n")
    (out / "summary.md").write_text("\n".join(summary_lines(record, command)))
    print("\n".join(summary_lines(record, command)))


if __name__ == "__main__":
    main()
