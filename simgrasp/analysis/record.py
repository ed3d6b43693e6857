"""One row of ``trials.jsonl``: the schema, once.

:class:`TrialRecord` is what a trial returns and what a run folder holds, one JSON object per
line (:meth:`TrialRecord.to_json` / :meth:`TrialRecord.from_json`, an exact round trip for
every row simgrasp writes). The README's "Output files" section describes the same fields.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any

from simgrasp.errors import UserError
from simgrasp.grasp.outcome import Failure

#: Fields written only when they have a value (a trial that stops early has no grasp pose).
_OPTIONAL = (
    "object_pose",
    "grasp_pose_robot",
    "execution",
    "error",
    "protocol",
    "calibration_error_mm",
    "object_friction",
    "table_height_m",
    "perturbation",
    "scene",
    "privileged",
    "grasp_kind",
)


@dataclass(frozen=True)
class TrialRecord:
    """What one trial was and how it ended.

    Attributes:
        object, category, split: the object (``split``: familiar, unseen or custom).
        trial: the trial's index for this object; ``seed``: its own seed.
        policy, depth_sensor: what ran it and which depth model it saw.
        calibration_residual_mm: RMS residual of the run's camera calibration [mm].
        protocol: the protocol it ran under (:mod:`simgrasp.bench.protocol`); None in rows
            written before protocols existed.
        calibration_error_mm: RMS misplacement of workspace points by the run's estimated
            calibration [mm] (None in older rows).
        object_friction: the sliding friction drawn for the object in this trial.
        table_height_m: the table height the fingertips were kept clear of [m] (estimated
            from depth under ``paper``).
        perturbation: the trial's drawn camera and light perturbation, when the run had any.
        success: the object ended >= 10 cm above its rest height touching both pads.
        detection_ok: the executed rectangle passes the rectangle metric against the view's
            ground truth; None when the view has none, or no rectangle was chosen.
        failure: why it failed (None on success).
        grasp: the executed rectangle ``{x, y, w, h, theta_deg}`` [px, deg], or None.
        score: the policy's score of that rectangle.
        n_ground_truth: ground-truth rectangles of the view.
        timings: wall-clock seconds per phase (a measurement, not part of the outcome).
        object_pose: ``{position_m, quat_wxyz}`` after settling (world frame).
        grasp_pose_robot: the executed grasp ``{position_m, approach, jaw_axis, opening_m}``
            in the robot frame.
        execution: IK errors, grasp depth, lift and a one-line ``detail``.
        error: the exception's message for the ``*_error`` failures.
        scene: in a clutter run, the attempt's place in its scene (``trial`` is then the
            scene's index, and ``object`` its target, ``none`` where it has none):
            ``{id, arrangement, attempt, objects, on_table, removed, departed, ended}``:
            the scene's objects, those on the table before the attempt, the one removed by
            a successful grasp (or None), those that left the table during it, and on the
            scene's last attempt why it ended (``cleared``, ``failures``, ``error``; else
            None).
        privileged: True when the policy read ground truth (the oracle); None otherwise.
        grasp_kind: ``pose`` when the policy returned 6-DoF grasp poses (their image
            rectangle is ``grasp``); None for rectangles.
    """

    object: str
    category: str
    split: str
    trial: int
    seed: int
    policy: str
    depth_sensor: str
    calibration_residual_mm: float
    protocol: str | None = None
    calibration_error_mm: float | None = None
    object_friction: float | None = None
    table_height_m: float | None = None
    perturbation: dict[str, list[float]] | None = None
    success: bool = False
    detection_ok: bool | None = None
    failure: Failure | None = None
    grasp: dict[str, float] | None = None
    score: float | None = None
    n_ground_truth: int = 0
    timings: dict[str, float] = field(default_factory=dict)
    object_pose: dict[str, list[float]] | None = None
    grasp_pose_robot: dict[str, Any] | None = None
    execution: dict[str, Any] | None = None
    error: str | None = None
    scene: dict[str, Any] | None = None
    privileged: bool | None = None
    grasp_kind: str | None = None

    @property
    def key(self) -> tuple[str, int]:
        """What identifies a row within a run: ``(object, trial)``; in a clutter run
        ``(scene id, attempt)``."""
        if self.scene is not None:
            return str(self.scene["id"]), int(self.scene["attempt"])
        return self.object, self.trial

    def to_json(self) -> dict[str, Any]:
        """The JSON object of this row (``failure`` as its string; optional fields only when
        set)."""
        row: dict[str, Any] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in _OPTIONAL and value is None:
                continue
            row[f.name] = value.value if isinstance(value, Failure) else value
        return row

    @classmethod
    def from_json(cls, row: dict[str, Any]) -> TrialRecord:
        """The record of one JSON row.

        Raises:
            UserError: a required field is missing, a field is unknown, or ``failure`` is not
                a :class:`Failure` value.
        """
        known = {f.name for f in fields(cls)}
        if unknown := sorted(set(row) - known):
            raise UserError(f"trial row has unknown fields {unknown}; known: {sorted(known)}")
        values = dict(row)
        if values.get("failure") is not None:
            try:
                values["failure"] = Failure(values["failure"])
            except ValueError:
                valid = ", ".join(f.value for f in Failure)
                raise UserError(
                    f"trial row has failure {row['failure']!r}; valid: {valid}"
                ) from None
        try:
            return cls(**values)
        except TypeError as error:  # a required field is missing
            raise UserError(f"trial row is incomplete: {error}") from None
