"""A bar chart of a run's summary: success and detection rate per category and split."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402 - after choosing the back end
import numpy as np  # noqa: E402


def plot_summary(summary: dict, path: Path) -> Path:
    """Write a PNG: per category, success and detection rates [%] of each split side by side."""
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
        values = [summary["splits"][split]["categories"].get(c, {}).get(kind) for c in categories]
        heights = [100 * v if v is not None else 0.0 for v in values]
        label = f"{split} {'success' if kind == 'success_rate' else 'detection'}"
        hatch = "" if kind == "success_rate" else "//"
        axes.bar(x + (i - (len(bars) - 1) / 2) * width, heights, width, label=label, hatch=hatch)
    axes.set_xticks(x, [c.capitalize() for c in categories])
    axes.set_ylabel("rate [%]")
    axes.set_ylim(0, 105)
    axes.set_title(f"simgrasp: {', '.join(summary['policies'])}")
    axes.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    axes.grid(axis="y", alpha=0.3)
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)
    return path
