"""Top-1 evaluation with the rectangle metric and the paper's Tables III and IV.

Results are data first: :func:`evaluate` returns one :class:`EvaluationRow` per test image
holding the top-1 prediction and its angle difference and Jaccard index with every ground
truth; every accuracy (any thresholds) is recomputed from those rows. A prediction is
correct when some ground truth has angle difference < the angle threshold and Jaccard index
> the Jaccard threshold (:func:`simgrasp.grasp.rectangle_metric`).

An image without a positive ground truth cannot be scored: every Cornell image has one, but
a simulated image where none of the tried candidates held (5.5 % of ``sim_v4_13500``) has
none, and counting its top-1 as wrong would cap the accuracy below 100 % whatever the
detector does. Such rows are kept (the data) and left out of every accuracy;
:func:`unscored` counts them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Protocol

import numpy as np

from simgrasp.data.cornell import CornellDataset
from simgrasp.grasp.rectangle import (
    METRIC_ANGLE_DEG,
    METRIC_JACCARD,
    Detections,
    angle_difference_deg,
    rotated_iou,
)

#: Table III: Jaccard thresholds at the 30 degree angle threshold.
JACCARD_THRESHOLDS = (0.20, 0.25, 0.30, 0.35)
#: Table IV: angle thresholds [deg] at Jaccard 0.25.
ANGLE_THRESHOLDS_DEG = (10.0, 15.0, 20.0, 25.0, 30.0)


@dataclass(frozen=True)
class EvaluationRow:
    """One test image: its top-1 prediction against its ground truths.

    Attributes:
        image_id: the image number.
        prediction: ``(x, y, w, h, theta_deg)`` in the image's pixels.
        score: graspable probability of the prediction.
        angle_difference_deg: per ground truth, modulo 180.
        jaccard: per ground truth, exact rotated IoU.
    """

    image_id: int
    prediction: tuple[float, ...]
    score: float
    angle_difference_deg: tuple[float, ...]
    jaccard: tuple[float, ...]

    def correct(self, angle_threshold_deg: float, jaccard_threshold: float) -> bool:
        angle = np.asarray(self.angle_difference_deg) < angle_threshold_deg
        return bool(np.any(angle & (np.asarray(self.jaccard) > jaccard_threshold)))

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, row: dict) -> EvaluationRow:
        """The row :meth:`to_dict` wrote (e.g. one line of ``eval --rows``)."""
        return cls(
            int(row["image_id"]),
            tuple(row["prediction"]),
            float(row["score"]),
            tuple(row["angle_difference_deg"]),
            tuple(row["jaccard"]),
        )


def evaluation_row(
    image_id: int, prediction: np.ndarray, score: float, grasps: np.ndarray
) -> EvaluationRow:
    """Compare one prediction ``(5,)`` with ground truth ``(M, 5)``."""
    grasps = np.asarray(grasps, dtype=np.float64).reshape(-1, 5)
    angle = np.atleast_1d(angle_difference_deg(prediction[4], grasps[:, 4]))
    jaccard = rotated_iou(prediction[None], grasps)[0]
    return EvaluationRow(
        int(image_id),
        tuple(map(float, prediction)),
        float(score),
        tuple(map(float, angle)),
        tuple(map(float, jaccard)),
    )


class BatchDetector(Protocol):
    """What :func:`evaluate` runs: an oriented-anchor
    :class:`~simgrasp.detectors.oriented_anchor.inference.Detector`, or any
    detector family with its ``detect_batch`` (top-1 first, at least one per image)."""

    def detect_batch(
        self,
        rgbs: Sequence[np.ndarray],
        depths_m: Sequence[np.ndarray | None],
        score_threshold: float = ...,
    ) -> list[Detections]: ...


def evaluate(
    detector: BatchDetector,
    dataset: CornellDataset,
    indices: Sequence[int] | np.ndarray,
    batch_size: int = 8,
) -> list[EvaluationRow]:
    """Top-1 rows for ``dataset[indices]`` (each image centre-cropped by the detector)."""
    rows = []
    indices = list(indices)
    for start in range(0, len(indices), batch_size):
        samples = [dataset[i] for i in indices[start : start + batch_size]]
        detections = detector.detect_batch(
            [s.rgb for s in samples], [s.depth_m for s in samples], score_threshold=np.inf
        )
        for sample, found in zip(samples, detections, strict=True):
            rows.append(
                evaluation_row(sample.image_id, found.rects[0], found.scores[0], sample.grasps)
            )
    return rows


def accuracy(
    rows: Sequence[EvaluationRow],
    angle_threshold_deg: float = METRIC_ANGLE_DEG,
    jaccard_threshold: float = METRIC_JACCARD,
) -> float:
    """Fraction of the rows with a ground truth whose prediction is correct at the given
    thresholds (NaN if none has one)."""
    scored = [r for r in rows if r.jaccard]
    if not scored:
        return float("nan")
    return float(np.mean([r.correct(angle_threshold_deg, jaccard_threshold) for r in scored]))


def unscored(rows: Sequence[EvaluationRow]) -> int:
    """How many rows have no ground truth, so no accuracy counts them."""
    return sum(1 for r in rows if not r.jaccard)


def simulated_summary(rows: Sequence[EvaluationRow], holds: dict[int, bool]) -> dict:
    """How the rectangle metric agrees with simulated trials of the same top-1 predictions
    (``holds``: image number -> whether its top-1 held when executed).

    ``top1_holds``: share of all images whose top-1 held. ``label_coverage``: of the scored
    images whose top-1 held, the share the metric (Jaccard > 0.25, angle < 30 deg) counts
    correct; a working grasp it counts wrong is one the labels miss. ``label_precision``:
    of the images the metric counts correct, the share whose top-1 held.
    """
    scored = [r for r in rows if r.jaccard]
    correct = {r.image_id for r in scored if r.correct(METRIC_ANGLE_DEG, METRIC_JACCARD)}
    held = {i for i, ok in holds.items() if ok}
    held_scored = [r.image_id for r in scored if r.image_id in held]

    def share(part: int, whole: int) -> float:
        return part / whole if whole else float("nan")

    matched = sum(i in correct for i in held_scored)
    n_held = sum(r.image_id in held for r in rows)
    return {
        "images": len(rows),
        "held": n_held,
        "top1_holds": share(n_held, len(rows)),
        "scored_held": len(held_scored),
        "scored_held_matching_a_label": matched,
        "label_coverage": share(matched, len(held_scored)),
        "correct": len(correct),
        "correct_held": len(correct & held),
        "label_precision": share(len(correct & held), len(correct)),
    }


def paper_tables(rows: Sequence[EvaluationRow]) -> dict[str, dict[str, float]]:
    """``{"jaccard": {"0.20": acc, ...}, "angle": {"10": acc, ...}}`` (Tables III and IV)."""
    return {
        "jaccard": {f"{j:.2f}": accuracy(rows, METRIC_ANGLE_DEG, j) for j in JACCARD_THRESHOLDS},
        "angle": {f"{a:g}": accuracy(rows, a, METRIC_JACCARD) for a in ANGLE_THRESHOLDS_DEG},
    }


def mean_tables(tables: Sequence[dict[str, dict[str, float]]]) -> dict[str, dict[str, float]]:
    """Average of per-fold :func:`paper_tables` (the paper reports the 5-fold mean)."""
    return {
        part: {key: float(np.mean([t[part][key] for t in tables])) for key in tables[0][part]}
        for part in tables[0]
    }


def format_tables(named_tables: dict[str, dict[str, dict[str, float]]]) -> str:
    """Text of Table III and Table IV with one line per name (e.g. fold 0..4, mean), in %."""
    first = next(iter(named_tables.values()))
    lines = []
    for part, title in (
        ("jaccard", "Table III: accuracy (%) at Jaccard thresholds (angle < 30 deg)"),
        ("angle", "Table IV: accuracy (%) at angle thresholds [deg] (Jaccard > 0.25)"),
    ):
        keys = list(first[part])
        lines += [title, f"{'':>8}" + "".join(f"{k:>8}" for k in keys)]
        for name, table in named_tables.items():
            lines.append(f"{name:>8}" + "".join(f"{100 * table[part][k]:8.1f}" for k in keys))
        lines.append("")
    return "\n".join(lines).rstrip()
