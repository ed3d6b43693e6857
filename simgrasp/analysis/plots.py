"""A bar chart of a run's summary: success and detection rate per category and split."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402 - after choosing the back end
import numpy as np  # noqa: E402


def plot_summary(summary: dict, path: Path) -> Path:
    """Write a PNG: per category, success and detection rates [%] of each split side by side,
    each with its Wilson 95 % interval as an error bar."""
    splits = list(summary["splits"])
    categories: list[str] = []
    for split in splits:
        for category in summary["splits"][split]["categories"]:
            if category not in categories:
                categories.append(category)
    bars = [(split, kind) for split in splits for kind in ("success_rate", "detection_rate")]
    width = 0.8 / len(bars)
    x = np.arange(len(categories))
    figure, axes = plt.subplots(figsize=(1.8 + 1.6 * len(categories), 4.0))
    for i, (split, kind) in enumerate(bars):
        tallies = [summary["splits"][split]["categories"].get(c, {}) for c in categories]
        heights = [100 * t[kind] if t.get(kind) is not None else 0.0 for t in tallies]
        errors = interval_errors(tallies, kind)
        label = f"{split} {'success' if kind == 'success_rate' else 'detection'}"
        hatch = "" if kind == "success_rate" else "//"
        axes.bar(
            x + (i - (len(bars) - 1) / 2) * width, heights, width, label=label, hatch=hatch,
            yerr=errors, capsize=2, error_kw={"elinewidth": 0.8},
        )  # fmt: skip
    title = f"simgrasp: {', '.join(summary['policies'])}"
    return _save_bars(figure, axes, x, categories, "rate [%]", title, path)


def interval_errors(tallies: list[dict], kind: str) -> np.ndarray:
    """``(2, N)`` error-bar lengths [percentage points] below and above each tally's rate
    ``kind`` (``success_rate`` or ``detection_rate``) to its Wilson 95 % bounds; zero for a
    tally without that rate."""
    interval = "wilson95" if kind == "success_rate" else "detection_wilson95"
    errors = []
    for tally in tallies:
        rate, bounds = tally.get(kind), tally.get(interval)
        if rate is None or not bounds:
            errors.append((0.0, 0.0))
        else:
            errors.append((max(100 * (rate - bounds[0]), 0.0), max(100 * (bounds[1] - rate), 0.0)))
    return np.array(errors, dtype=float).reshape(-1, 2).T


def _save_bars(figure, axes, x: np.ndarray, groups: list[str], ylabel: str, title: str,
               path: Path) -> Path:  # fmt: skip
    """Label a grouped bar chart (groups along x, rates [%] up, the legend outside) and
    write it to ``path``."""
    axes.set_xticks(x, [g.capitalize() for g in groups])
    axes.set_ylabel(ylabel)
    axes.set_ylim(0, 105)
    axes.set_title(title)
    axes.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    axes.grid(axis="y", alpha=0.3)
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)
    return path


def plot_success_against_calibration(runs: dict[str, dict], path: Path) -> Path:
    """Write a PNG: each calibration draw's success rate [%] against its workspace error
    [mm], one marker series per run (``runs``: label -> the run's ``draws.json`` content)."""
    figure, axes = plt.subplots(figsize=(6.0, 4.0))
    for label, draws in runs.items():
        errors = draws["calibration_error_mm"]
        rates = [100 * r if r is not None else np.nan for r in draws["overall"]["draw_rates"]]
        axes.plot(errors, rates, "o", label=label, alpha=0.8)
    axes.set_xlabel("calibration's workspace error [mm]")
    axes.set_ylabel("success rate of the draw's trials [%]")
    axes.set_ylim(0, 105)
    axes.grid(alpha=0.3)
    axes.legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)
    return path


def plot_comparison(comparison: dict, path: Path) -> Path:
    """Write a PNG: per category and in total, each policy's success rate [%] with its
    Wilson 95 % interval as an error bar (``comparison``: ``compare.json``'s content)."""
    names = list(comparison["policies"])
    groups = [*comparison["policies"][names[0]]["categories"], "total"]
    width = 0.8 / len(names)
    x = np.arange(len(groups))
    figure, axes = plt.subplots(figsize=(1.8 + 1.4 * len(groups), 4.0))
    for i, name in enumerate(names):
        rates = [
            comparison["policies"][name]["categories"].get(g, {}) if g != "total"
            else comparison["policies"][name]
            for g in groups
        ]  # fmt: skip
        heights = np.array([100 * (r.get("success_rate") or 0.0) for r in rates])
        low = np.array([100 * r["wilson95"][0] for r in rates])
        high = np.array([100 * r["wilson95"][1] for r in rates])
        errors = np.vstack([heights - low, high - heights])
        axes.bar(x + (i - (len(names) - 1) / 2) * width, heights, width, label=name,
                 yerr=errors, capsize=3)  # fmt: skip
    title = f"simgrasp compare: {comparison['scope']}, {comparison['trials']} trials"
    return _save_bars(figure, axes, x, groups, "success rate [%], Wilson 95 %", title, path)
