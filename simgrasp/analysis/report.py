"""Summaries and tables derived from trial rows alone (``trials.jsonl``).

Everything here is a pure function of the rows, so ``simgrasp report RUN_DIR`` recomputes the
same ``summary.json`` and ``table.md`` that ``simgrasp run`` wrote. The table has the form of
the paper's robot table: per category, each object's Suc./Tr. and Det./Tr., the category
average, and familiar/unseen totals side by side.

Rates are shown in whole percent with a Wilson 95 % interval beside every average and total
(``27 / 30 (90%, 74–97%)``): on a few hundred trials a tenth of a percent is noise, and the
interval says how much the sample can tell.
"""

from __future__ import annotations

import json
import sys
from collections import Counter, defaultdict
from collections.abc import Iterable, Sequence
from pathlib import Path

from simgrasp.analysis.media_index import write_media_index
from simgrasp.analysis.record import TrialRecord
from simgrasp.analysis.run_rows import TRIALS_FILE, read_run_rows
from simgrasp.analysis.stats import wilson_interval
from simgrasp.errors import UserError
from simgrasp.output_paths import write_text_atomically

#: The paper's category order; other (user) categories follow alphabetically.
CATEGORY_ORDER = ("fruits", "tools", "containers", "others")
SPLIT_ORDER = ("familiar", "unseen", "custom")

SUMMARY_FILE = "summary.json"
TABLE_FILE = "table.md"


def read_trials(run_dir: Path) -> list[TrialRecord]:
    """The trials of ``run_dir/trials.jsonl``, each row checked as ``--resume`` checks it
    (:func:`~simgrasp.analysis.run_rows.read_run_rows`: the record's types, the trial list
    of ``run.json``, no repeats). A torn last line (its run stopped while writing it) is not
    counted, with a warning, as ``--resume`` drops it.

    Raises:
        UserError: the file is missing or empty, or a row is not kept (line and field named).
    """
    path = Path(run_dir) / TRIALS_FILE
    if not path.is_file():
        raise UserError(f"{path} not found: RUN_DIR must be a folder written by 'simgrasp run'")
    rows = read_run_rows(run_dir)
    if rows.torn_line is not None:
        print(
            f"simgrasp: warning: {path}:{rows.torn_line}: a torn last line (the run stopped "
            "while writing it) is not counted; --resume drops it and runs that trial again",
            file=sys.stderr,
        )
    if not rows.records:
        raise UserError(f"{path} holds no trials")
    return rows.records


def _rate(numerator: int, denominator: int) -> float | None:
    return None if denominator == 0 else numerator / denominator


def _wilson95(numerator: int, denominator: int) -> list[float] | None:
    """The Wilson 95 % interval ``[low, high]`` (fractions, 4 digits); None for no trials."""
    if denominator == 0:
        return None
    return [round(bound, 4) for bound in wilson_interval(numerator, denominator)]


def _tally(rows: Sequence[TrialRecord]) -> dict:
    trials = len(rows)
    successes = sum(r.success for r in rows)
    judged = [r for r in rows if r.detection_ok is not None]
    detections = sum(bool(r.detection_ok) for r in judged)
    return {
        "trials": trials,
        "successes": successes,
        "success_rate": _rate(successes, trials),
        "wilson95": _wilson95(successes, trials),
        "detections": detections,
        "detections_judged": len(judged),
        "detection_rate": _rate(detections, len(judged)),
        "detection_wilson95": _wilson95(detections, len(judged)),
    }


def _category_key(category: str) -> tuple[int, str]:
    order = CATEGORY_ORDER.index(category) if category in CATEGORY_ORDER else len(CATEGORY_ORDER)
    return order, category


def summarize(rows: Sequence[TrialRecord]) -> dict:
    """The run summary: tallies per object, category and split, failures, mean timings.

    Every tally holds counts, rates (fractions) and Wilson 95 % intervals: ``wilson95`` of the
    success rate over all trials and ``detection_wilson95`` of the detection rate over the
    judged trials, each ``[low, high]`` rounded to 4 digits, or None without trials.
    """
    by_split: dict[str, dict[str, dict[str, list[TrialRecord]]]] = defaultdict(
        lambda: defaultdict(lambda: defaultdict(list))
    )
    for row in rows:
        by_split[row.split][row.category][row.object].append(row)

    splits = {}
    for split in sorted(by_split, key=lambda s: SPLIT_ORDER.index(s)):
        categories = {}
        for category in sorted(by_split[split], key=_category_key):
            objects = by_split[split][category]
            category_rows = [r for name in objects for r in objects[name]]
            categories[category] = {
                **_tally(category_rows),
                "objects": {name: _tally(objects[name]) for name in objects},  # run order
            }
        split_rows = [r for c in by_split[split].values() for o in c.values() for r in o]
        splits[split] = {**_tally(split_rows), "categories": categories}

    phases: dict[str, list[float]] = defaultdict(list)
    for row in rows:
        for phase, seconds in row.timings.items():
            phases[phase].append(float(seconds))
    failures = Counter(row.failure.value for row in rows if row.failure is not None)
    runs = sorted({(r.policy, r.depth_sensor) for r in rows})
    residuals = sorted({r.calibration_residual_mm for r in rows})
    errors = sorted({r.calibration_error_mm for r in rows if r.calibration_error_mm is not None})
    return {
        "policies": sorted({policy for policy, _ in runs}),
        "privileged_policies": sorted({r.policy for r in rows if r.privileged}),
        "protocols": sorted({r.protocol or "unrecorded" for r in rows}),
        "depth_sensors": sorted({sensor for _, sensor in runs}),
        "calibration_residual_mm": residuals[0] if len(residuals) == 1 else residuals,
        "calibration_error_mm": _one_or_all(errors),
        "views_without_ground_truth": sum(r.n_ground_truth == 0 for r in rows),
        "overall": _tally(rows),
        "splits": splits,
        "failures": dict(sorted(failures.items())),
        "mean_seconds": {phase: round(sum(v) / len(v), 6) for phase, v in sorted(phases.items())},
    }


def _one_or_all(values: list[float]) -> float | list[float] | None:
    """The one value every row shares, the sorted list when they differ, None for none."""
    if not values:
        return None
    return values[0] if len(values) == 1 else values


def format_header(summary: dict) -> str:
    """One line above the table: the protocol, depth sensor and calibration it ran with (and
    a mark when the policy is privileged: it read ground truth)."""
    error = summary.get("calibration_error_mm")
    privileged = summary.get("privileged_policies") or []
    mark = f"PRIVILEGED policy {', '.join(privileged)} (reads ground truth); " if privileged else ""
    return (
        f"{mark}protocol {', '.join(summary.get('protocols', ['unrecorded']))}; depth "
        f"{', '.join(summary['depth_sensors'])}; calibration error "
        f"{'n/a' if error is None else error} mm RMS over the workspace (residual "
        f"{summary['calibration_residual_mm']} mm)\n"
    )


def _fraction(tally: dict, key: str, judged: str) -> str:
    denominator = tally[judged]
    return "n/a" if denominator == 0 else f"{tally[key]} / {denominator}"


def _percent(rate: float | None) -> str:
    """A rate (a fraction) in whole percent: ``0.9`` -> ``90%``."""
    return "n/a" if rate is None else f"{100 * rate:.0f}%"


def _with_interval(tally: dict, key: str, judged: str) -> str:
    """``tally[key]`` of ``tally[judged]`` with its rate and Wilson 95 % interval in whole
    percent: ``27 / 30 (90%, 74–97%)``; ``n/a`` without trials. The interval is recomputed
    from the counts, so a summary written before intervals were stored formats the same."""
    denominator = tally[judged]
    if denominator == 0:
        return "n/a"
    low, high = wilson_interval(tally[key], denominator)
    return (
        f"{tally[key]} / {denominator} ({_percent(tally[key] / denominator)}, "
        f"{100 * low:.0f}–{100 * high:.0f}%)"
    )


def _success_cell(tally: dict) -> str:
    return _with_interval(tally, "successes", "trials")


def _detection_cell(tally: dict) -> str:
    return _with_interval(tally, "detections", "detections_judged")


def _split_column(split: str, summary: dict) -> list[tuple[str, str, str, str]]:
    """Rows ``(kind, label, suc, det)`` for one side of the table; kind: header/object/avg."""
    lines: list[tuple[str, str, str, str]] = []
    for category, tally in summary["splits"][split]["categories"].items():
        lines.append(("header", category.capitalize(), "", ""))
        for name, obj in tally["objects"].items():
            lines.append(
                (
                    "object",
                    name,
                    _fraction(obj, "successes", "trials"),
                    _fraction(obj, "detections", "detections_judged"),
                )
            )
        lines.append(("average", "Average", _success_cell(tally), _detection_cell(tally)))
    return lines


def format_table(summary: dict) -> str:
    """The paper-style robot table as Markdown (splits side by side, categories as blocks).

    Object cells are counts (``k / n``); each category average and split total also gives the
    rate and its Wilson 95 % interval in whole percent (Det./Tr. over the judged trials).
    """
    splits = list(summary["splits"])
    header = " || ".join(f"{split.capitalize()} | Suc./Tr. | Det./Tr." for split in splits)
    divider = " || ".join("--- | :---: | :---:" for _ in splits)
    columns = {split: _split_column(split, summary) for split in splits}
    categories = []
    for split in splits:
        for category in summary["splits"][split]["categories"]:
            if category not in categories:
                categories.append(category)
    categories.sort(key=_category_key)

    out = [f"| {header} |", f"| {divider} |"]
    for category in categories:
        blocks: dict[str, list[tuple[str, str, str, str]]] = {}
        for split in splits:
            rows = columns[split]
            label = category.capitalize()
            start = next(
                (i for i, r in enumerate(rows) if r[0] == "header" and r[1] == label), None
            )
            if start is None:
                blocks[split] = []
                continue
            end = next(
                (i for i in range(start + 1, len(rows)) if rows[i][0] == "header"), len(rows)
            )
            blocks[split] = rows[start + 1 : end]
        out.append(f"| **{category.capitalize()}** |" + " |" * (4 * len(splits) - 2))
        height = max(len(b) for b in blocks.values())
        for i in range(height):
            cells = []
            for split in splits:
                block = blocks[split]
                if i < len(block):
                    kind, label, suc, det = block[i]
                    label = f"*{label}*" if kind == "average" else label
                    cells.append(f"{label} | {suc} | {det}")
                else:
                    cells.append(" | | ")
            out.append(f"| {' || '.join(cells)} |")
    totals = " || ".join(
        f"Total | {_success_cell(summary['splits'][s])} | {_detection_cell(summary['splits'][s])}"
        for s in splits
    )
    out.append(f"| {totals} |")
    return "\n".join(out) + "\n"


def format_overview(summary: dict) -> str:
    """A few lines under the table: overall rates with their Wilson 95 % intervals, failures,
    timing, calibration."""
    overall = summary["overall"]
    lines = [
        f"policy: {', '.join(summary['policies'])}; depth sensor: "
        f"{', '.join(summary['depth_sensors'])}; calibration residual: "
        f"{summary['calibration_residual_mm']} mm",
        f"overall: success {_success_cell(overall)}, detection {_detection_cell(overall)}",
        "failures: " + (", ".join(f"{k} {v}" for k, v in summary["failures"].items()) or "none"),
        f"views without ground truth: {summary.get('views_without_ground_truth', 'n/a')} of "
        f"{overall['trials']}",
        "mean wall time per trial [s]: "
        + ", ".join(f"{k} {v:.3f}" for k, v in summary["mean_seconds"].items()),
    ]
    return "\n".join(lines) + "\n"


def summarize_clutter(rows: Sequence[TrialRecord]) -> dict:
    """The summary of a clutter run's attempt rows: per scene its objects (those that came to
    rest in the workspace; ``drawn``: all it was given), attempts, successes, objects cleared
    (removed by a successful grasp) and how it ended; overall the
    attempts' success rate and the percent of objects cleared (each with a Wilson 95 %
    interval), the mean percent cleared per scene, failures and per-target-category tallies.
    """
    scenes: dict[str, dict] = {}
    for row in rows:
        assert row.scene is not None
        entry = scenes.setdefault(
            row.scene["id"],
            {
                "drawn": len(row.scene["objects"]),
                "objects": len(row.scene["on_table"]),  # before the first attempt
                "attempts": 0,
                "successes": 0,
                "ended": None,
            },
        )
        entry["attempts"] += 1
        entry["successes"] += int(row.success)
        entry["ended"] = row.scene.get("ended") or entry["ended"]
    for entry in scenes.values():
        cleared = entry["successes"] / entry["objects"] if entry["objects"] else 0.0
        entry["percent_cleared"] = round(100 * cleared, 2)
    objects = sum(s["objects"] for s in scenes.values())
    cleared = sum(s["successes"] for s in scenes.values())
    by_category: dict[str, list[TrialRecord]] = defaultdict(list)
    for row in rows:
        by_category[row.category].append(row)
    failures = Counter(row.failure.value for row in rows if row.failure is not None)
    errors = sorted({r.calibration_error_mm for r in rows if r.calibration_error_mm is not None})
    return {
        "clutter": True,
        "policies": sorted({r.policy for r in rows}),
        "privileged_policies": sorted({r.policy for r in rows if r.privileged}),
        "protocols": sorted({r.protocol or "unrecorded" for r in rows}),
        "arrangements": sorted({str(r.scene["arrangement"]) for r in rows if r.scene}),
        "depth_sensors": sorted({r.depth_sensor for r in rows}),
        "calibration_residual_mm": _one_or_all(sorted({r.calibration_residual_mm for r in rows})),
        "calibration_error_mm": _one_or_all(errors),
        "overall": _tally(rows),
        "scenes": scenes,
        "objects": objects,
        "cleared": cleared,
        "cleared_rate": _rate(cleared, objects),
        "cleared_wilson95": _wilson95(cleared, objects),
        "mean_percent_cleared": round(
            sum(s["percent_cleared"] for s in scenes.values()) / max(len(scenes), 1), 2
        ),
        "target_categories": {
            c: _tally(by_category[c]) for c in sorted(by_category, key=_category_key)
        },
        "failures": dict(sorted(failures.items())),
    }


def format_clutter_report(summary: dict) -> str:
    """A clutter run's report: the header line, one table row per scene, and the totals."""
    lines = [
        "| Scene | Objects | Attempts | Successes | Cleared | Ended |",
        "| --- | :---: | :---: | :---: | :---: | --- |",
    ]
    for scene_id, s in summary["scenes"].items():
        lines.append(
            f"| {scene_id} | {s['objects']} | {s['attempts']} | {s['successes']} | "
            f"{s['percent_cleared']:.0f}% | {s['ended']} |"
        )
    overall = summary["overall"]
    cleared = {"successes": summary["cleared"], "trials": summary["objects"]}
    totals = [
        f"arrangement: {', '.join(summary['arrangements'])}; policy: "
        f"{', '.join(summary['policies'])}; {len(summary['scenes'])} scenes",
        f"success per attempt: {_success_cell(overall)}",
        f"objects cleared: {_with_interval(cleared, 'successes', 'trials')}; mean per scene "
        f"{summary['mean_percent_cleared']:.0f}%",
        f"detection per attempt: {_detection_cell(overall)}",
        "by target category: "
        + ", ".join(
            f"{c} {_fraction(t, 'successes', 'trials')}"
            for c, t in summary["target_categories"].items()
        ),
        "failures: " + (", ".join(f"{k} {v}" for k, v in summary["failures"].items()) or "none"),
    ]
    return format_header(summary) + "\n" + "\n".join(lines) + "\n\n" + "\n".join(totals) + "\n"


def format_report(summary: dict) -> str:
    """The whole report, as ``table.md`` holds it and the commands print it: the header line,
    the paper-style table and the overview, a blank line between them (a clutter run's:
    :func:`format_clutter_report`)."""
    if summary.get("clutter"):
        return format_clutter_report(summary)
    return format_header(summary) + "\n" + format_table(summary) + "\n" + format_overview(summary)


def summarize_rows(rows: Sequence[TrialRecord]) -> dict:
    """:func:`summarize_clutter` for a clutter run's rows, else :func:`summarize`."""
    if rows and all(r.scene is not None for r in rows):
        return summarize_clutter(rows)
    return summarize(rows)


def write_report(run_dir: Path, rows: Iterable[TrialRecord]) -> dict:
    """Write ``summary.json`` and ``table.md`` for ``rows`` into ``run_dir``, and its media
    page ``index.html`` when the trials saved media; return the summary."""
    rows = list(rows)
    summary = summarize_rows(rows)
    run_dir = Path(run_dir)
    write_text_atomically(run_dir / SUMMARY_FILE, json.dumps(summary, indent=2) + "\n")
    write_text_atomically(run_dir / TABLE_FILE, format_report(summary))
    write_media_index(run_dir, rows, f"simgrasp run {run_dir.name}")
    return summary
