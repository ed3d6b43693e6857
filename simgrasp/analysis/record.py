"""One row of ``trials.jsonl``: the schema, once.

:class:`TrialRecord` is what a trial returns and what a run folder holds, one JSON object per
line (:meth:`TrialRecord.to_json` / :meth:`TrialRecord.from_json`, an exact round trip for
every row simgrasp writes). The README's "Output files" section describes the same fields.
"""

from __future__ import annotations

import types
from dataclasses import MISSING, dataclass, field, fields
from enum import Enum
from functools import cache
from typing import Any, Union, get_args, get_origin, get_type_hints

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
    "calibration_draw",
    "object_friction",
    "table_height_m",
    "perturbation",
    "scene",
    "privileged",
    "grasp_kind",
    "policy_exit_status",
    "collision",
    "media",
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
        calibration_draw: which of the run's calibration draws the trial used (None: a run
            of one draw).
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
        policy_exit_status: for ``policy_crashed``, the exit status of the policy's
            process (negative: the number of the signal that killed it, -11 for SIGSEGV).
        collision: for a user's mesh, how its collision parts were made: ``{method,
            parts, seconds}`` (:class:`~simgrasp.objects.asset.CollisionSource`); None for
            the library's objects.
        media: with ``--save-media``, the trial's media relative to the run folder, without
            suffix (``media/<stem>``: ``.png`` its picture, ``.mp4`` its video if it moved).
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
    calibration_draw: int | None = None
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
    policy_exit_status: int | None = None
    collision: dict[str, Any] | None = None
    media: str | None = None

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
        """The record of one JSON row, checked against this class's own field types.

        The fields without a default are required, and so is the outcome (``success``,
        ``failure``, ``detection_ok``: a row without it is not counted as anything); the
        others may be absent (their default) or, where optional, null. Each value must have
        its field's type (``int`` is not ``bool`` and not ``"2"``; a ``float`` field takes a
        JSON integer), nested dicts and lists included.

        Raises:
            UserError: ``field NAME: ...``, naming the first field that is unknown, missing
                or of the wrong type (``failure``: a :class:`Failure` value).
        """
        if not isinstance(row, dict):
            raise UserError(f"not a JSON object but {_json_type(row)}")
        hints = _field_types()
        if unknown := sorted(set(row) - set(hints)):
            raise UserError(f"field {unknown[0]}: unknown; known fields: {', '.join(hints)}")
        for name, hint in hints.items():
            if name not in row:
                if name not in _required_fields():
                    continue
                raise UserError(f"field {name}: missing (every row has it)")
            problem = type_problem(row[name], hint)
            if problem is not None:
                raise UserError(f"field {name}{problem}")
        values = dict(row)
        if values.get("failure") is not None:
            values["failure"] = Failure(values["failure"])
        return cls(**values)


#: Fields with a default that a row must still hold: its outcome.
_OUTCOME = ("success", "failure", "detection_ok")


@cache
def _required_fields() -> frozenset[str]:
    no_default = {
        f.name for f in fields(TrialRecord) if f.default is MISSING and f.default_factory is MISSING
    }
    return frozenset(no_default | set(_OUTCOME))


@cache
def _field_types() -> dict[str, Any]:
    return get_type_hints(TrialRecord)


def _json_type(value: object) -> str:
    names = {bool: "a boolean", int: "an integer", float: "a number", str: "a string"}
    names.update({list: "a list", dict: "an object", type(None): "null"})
    shown = repr(value) if len(repr(value)) <= 40 else repr(value)[:37] + "..."
    return f"{names.get(type(value), type(value).__name__)} {shown}"


def _expected(hint: Any) -> str:
    """What values of ``hint`` are, in words (``an integer``, ``null or a number``)."""
    if hint is Any:
        return "any value"
    if hint is type(None):
        return "null"
    if get_origin(hint) in (Union, types.UnionType):
        return " or ".join(_expected(a) for a in get_args(hint))
    if isinstance(hint, type) and issubclass(hint, Enum):
        return "one of " + ", ".join(str(m.value) for m in hint)
    names = {bool: "a boolean", int: "an integer", float: "a number", str: "a string"}
    if hint in names:
        return names[hint]
    if get_origin(hint) is dict:
        return f"an object of {_expected(get_args(hint)[1])}"
    if get_origin(hint) is list:
        return f"a list of {_expected(get_args(hint)[0])}"
    return str(hint)


def type_problem(value: object, hint: Any) -> str | None:
    """Why the JSON ``value`` is not of the type ``hint`` (``": expected an integer, got a
    string '2'"``; a nested value's key or index first, ``.total: ...``), or None when it
    is. Handles the types a :class:`TrialRecord` field has: str, int, float, bool, None,
    enums, unions, ``dict[str, X]``, ``list[X]`` and ``Any``."""
    origin = get_origin(hint)
    if hint is Any:
        return None
    if origin in (Union, types.UnionType):
        problems = [type_problem(value, a) for a in get_args(hint)]
        if any(p is None for p in problems):
            return None
        nested = [p for p in problems if p is not None and not p.startswith(": expected")]
        return nested[0] if nested else f": expected {_expected(hint)}, got {_json_type(value)}"
    if origin is dict:
        if not isinstance(value, dict):
            return f": expected {_expected(hint)}, got {_json_type(value)}"
        for key, item in value.items():
            problem = type_problem(item, get_args(hint)[1])
            if problem is not None:
                return f".{key}{problem}"
        return None
    if origin is list:
        if not isinstance(value, list):
            return f": expected {_expected(hint)}, got {_json_type(value)}"
        for index, item in enumerate(value):
            problem = type_problem(item, get_args(hint)[0])
            if problem is not None:
                return f"[{index}]{problem}"
        return None
    return (
        None
        if _is_instance(value, hint)
        else (f": expected {_expected(hint)}, got {_json_type(value)}")
    )


def _is_instance(value: object, hint: Any) -> bool:
    if hint is type(None):
        return value is None
    if isinstance(hint, type) and issubclass(hint, Enum):
        return any(value == m.value for m in hint) and isinstance(value, str)
    if hint is float:
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if hint is int:
        return isinstance(value, int) and not isinstance(value, bool)
    return isinstance(value, hint)
