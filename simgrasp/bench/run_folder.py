"""A run folder as a record: what was asked (``run.json``), one writer, rows never lost.

A run folder holds:

- ``run.json``, written when a run starts: every input that changes rows (the trial list
  with its seeds, each object with the sha256 of its mesh, the policy with its checkpoint's
  sha256, the full :class:`~simgrasp.bench.trial.TrialConfig`) and, as provenance that does not
  change the rows' meaning, simgrasp's version, git revision and library versions, and the
  command line that started the run (``command``; None from the Python API).
- ``trials.jsonl``, one row per finished trial, each appended in one write, flushed and
  fsynced, so a crash or ``kill -9`` leaves at most a torn last line, which a resume drops.
- ``.lock``, held with ``flock`` by the one process writing the folder; the kernel releases
  it when that process ends, however it ends, and a run that ends normally removes it.

:func:`open_run_folder` is the only way in. Into a folder that already holds rows it needs
``FolderMode.RESUME`` (the recorded inputs must match) or ``FolderMode.OVERWRITE``; rows are
never deleted otherwise. A resume keeps only rows that every reader keeps
(:mod:`simgrasp.analysis.run_rows`: the record's types, the trial list, no repeats), cuts
off a torn last line and completes a last row that lacks its newline.
"""

from __future__ import annotations

import errno
import fcntl
import hashlib
import json
import os
import platform
import sys
from collections import Counter
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import asdict
from enum import Enum
from importlib import metadata
from pathlib import Path

import simgrasp
from simgrasp.analysis.record import TrialRecord
from simgrasp.analysis.report import SUMMARY_FILE, TABLE_FILE
from simgrasp.analysis.run_rows import RUN_FILE, TRIALS_FILE, parse_lines, read_run_rows
from simgrasp.errors import UserError
from simgrasp.objects.asset import ObjectAsset
from simgrasp.output_paths import writable_folder, write_text_atomically
from simgrasp.provenance import git_revision

LOCK_FILE = ".lock"
#: Bumped when run.json's layout changes.
RUN_FORMAT = 1
#: Files of a run that ``--overwrite`` replaces.
_RUN_OUTPUTS = (TRIALS_FILE, SUMMARY_FILE, TABLE_FILE, RUN_FILE, "errors.log")
_PROVENANCE_PACKAGES = ("mujoco", "torch", "numpy", "trimesh", "manifold3d", "scipy", "mink")


class FolderMode(str, Enum):
    """What to do with rows already in the folder."""

    NEW = "new"  # refuse a folder that holds rows
    RESUME = "resume"  # keep them (the recorded inputs must match) and run the rest
    OVERWRITE = "overwrite"  # replace them


def file_sha256(path: Path) -> str:
    """The sha256 (hex) of the bytes of ``path``."""
    digest = hashlib.sha256()
    with Path(path).open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def run_inputs(
    assets: Sequence[ObjectAsset],
    trial_keys: list[list],
    policy_name: str,
    policy_source: Path | None,
    config,
    run_seed: int | None,
) -> dict:
    """Everything that changes a run's rows, as JSON-ready values.

    Args:
        assets: the objects the run's trials use (repeats allowed).
        trial_keys: the run's trial list, one JSON-ready entry per trial (``[object, trial,
            seed]``; a clutter run's ``[scene id, seed, object names]``).
        policy_name: the policy's label in the rows.
        policy_source: the checkpoint file of a learned policy (hashed), else None.
        config: the run's :class:`~simgrasp.bench.trial.TrialConfig`.
        run_seed: the seed the trial seeds were derived from, if the caller knows it.
    """
    by_name = {a.name: a for a in assets}
    objects = [
        {
            "name": a.name,
            "category": a.category,
            "split": a.split,
            "visual_sha256": file_sha256(a.visual_mesh),
            "collision_sha256": [file_sha256(p) for p in a.collision_meshes],
            "mass_kg": a.mass_kg,
            "material": a.material,
            "friction_range": list(a.friction_range),
            # a user's mesh: which method made its collision parts and how many (not how
            # long: a rebuilt cache must not make a resumed run's inputs differ)
            **({} if a.collision is None else {"collision": _collision_inputs(a)}),
        }
        for a in by_name.values()
    ]
    policy = {"name": policy_name, "checkpoint_sha256": None}
    if policy_source is not None:
        policy["checkpoint_sha256"] = file_sha256(policy_source)
    return json.loads(
        json.dumps(
            {
                "seed": run_seed,
                "objects": objects,
                "trials": trial_keys,
                "policy": policy,
                "config": asdict(config),
            }
        )
    )


def _collision_inputs(asset: ObjectAsset) -> dict:
    """What of a user mesh's collision source changes rows: its method and part count."""
    assert asset.collision is not None
    return {k: v for k, v in asset.collision.as_dict().items() if k != "seconds"}


def provenance() -> dict:
    """What made the rows: simgrasp's version and git revision, Python, library versions."""
    versions: dict[str, str | None] = {}
    for package in _PROVENANCE_PACKAGES:
        try:
            versions[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            versions[package] = None
    return {
        "simgrasp": simgrasp.__version__,
        "git_revision": git_revision(),
        "python": platform.python_version(),
        "machine": platform.machine(),
        "packages": versions,
    }


def input_differences(recorded: dict, requested: dict, prefix: str = "") -> list[str]:
    """One line per field in which ``requested`` differs from ``recorded`` (nested fields
    as ``config.execution.hold_s``; the object and trial lists summarised)."""
    lines = []
    for key in sorted(recorded.keys() | requested.keys()):
        old, new = recorded.get(key), requested.get(key)
        name = f"{prefix}{key}"
        if old == new:
            continue
        if isinstance(old, dict) and isinstance(new, dict):
            lines += input_differences(old, new, prefix=f"{name}.")
        elif key == "objects" and not prefix:
            lines.append(f"objects: {_objects_difference(old or [], new or [])}")
        elif key == "trials" and not prefix:
            lines.append(_trials_difference(old or [], new or []))
        else:
            lines.append(f"{name}: {json.dumps(old)} recorded, {json.dumps(new)} asked for")
    return lines


def _trials_difference(old: list, new: list) -> str:
    """The trial lists' difference in the user's units: trials per object where every
    object has the same count (``--trials``), trials in all otherwise."""

    def per_object(keys: list) -> set[int]:
        return set(Counter(str(key[0]) for key in keys).values())

    before, after = per_object(old), per_object(new)
    if len(before) == len(after) == 1 and before != after:
        return f"trials per object: {before.pop()} recorded, {after.pop()} asked for"
    if len(old) == len(new):
        return f"trials: {len(old)} recorded, as many asked for, with other trial seeds"
    return f"trials: {len(old)} recorded, {len(new)} asked for"


def _objects_difference(old: list[dict], new: list[dict]) -> str:
    before, after = {o["name"]: o for o in old}, {o["name"]: o for o in new}
    parts = []
    if added := sorted(after.keys() - before.keys()):
        parts.append(f"added {', '.join(added)}")
    if removed := sorted(before.keys() - after.keys()):
        parts.append(f"removed {', '.join(removed)}")
    if changed := sorted(n for n in before.keys() & after.keys() if before[n] != after[n]):
        parts.append(f"other mesh or properties for {', '.join(changed)}")
    return "; ".join(parts) or "another order"


class RunFolder:
    """A run folder opened for writing by this process (see :func:`open_run_folder`).

    Attributes:
        path: the folder.
        rows: the trials in ``trials.jsonl``: those kept when it was opened (on resume), then
            each appended one.
        resume_hint: the command that continues this run, for messages.
    """

    def __init__(self, path: Path, rows: list[TrialRecord], resume_hint: str) -> None:
        self.path = path
        self.rows = rows
        self.resume_hint = resume_hint
        self._trials = (path / TRIALS_FILE).open("ab")

    def append(self, *records: TrialRecord) -> None:
        """Append rows durably, in one write (a trial's row, or all of a clutter scene's);
        on a failed write (a full disk), remove what was written of them and raise a
        :class:`UserError` that says how to continue."""
        data = "".join(json.dumps(r.to_json()) + "\n" for r in records).encode()
        start = self._trials.tell()
        try:
            self._trials.write(data)
            self._trials.flush()
            os.fsync(self._trials.fileno())
        except OSError as error:
            self._discard_from(start)
            raise UserError(
                f"cannot write {self.path / TRIALS_FILE} ({_reason(error)}); the "
                f"{len(self.rows)} trials done are kept; make room, then continue with: "
                f"{self.resume_hint}"
            ) from None
        self.rows.extend(records)

    def _discard_from(self, offset: int) -> None:
        try:
            self._trials.close()
        except OSError:
            pass  # its buffer held the torn row; the truncation below removes it on disk
        with (self.path / TRIALS_FILE).open("r+b") as f:
            f.truncate(offset)
        self._trials = (self.path / TRIALS_FILE).open("ab")

    def close(self) -> None:
        self._trials.close()


def _reason(error: OSError) -> str:
    if error.errno == errno.ENOSPC:
        return "no space left on the device"
    return error.strerror or str(error)


@contextmanager
def open_run_folder(
    path: Path,
    inputs: dict,
    mode: FolderMode,
    resume_hint: str,
    calibration: dict | None = None,
    command: str | None = None,
    policy_process: dict | None = None,
    policy_spec: str | None = None,
) -> Iterator[RunFolder]:
    """Lock ``path`` for this process, check or write ``run.json``, and yield the folder.

    ``calibration`` (the run's estimated camera calibration, its residual and error),
    ``command`` (the command line that started the run), ``policy_process`` (where the
    policy runs, and its time limits: :func:`~simgrasp.policies.isolation.limits_record`)
    and ``policy_spec`` (how the policy was named, ``LABEL=SPEC`` as given; its label and
    checkpoint sha256 are inputs) are recorded in a new ``run.json`` beside the inputs; they
    are not compared on resume.

    Raises:
        UserError: the folder cannot be written; another process holds it; it holds rows
            and ``mode`` is NEW; ``mode`` is RESUME and the recorded inputs differ from
            ``inputs`` (each field named) or were never recorded; ``trials.jsonl`` has a
            damaged line that is not the last.
    """
    path = writable_folder(path, "--out")
    path.mkdir(parents=True, exist_ok=True)
    with _exclusive_lock(path):
        recorded = {"calibration": calibration, "command": command, "policy_spec": policy_spec}
        rows = _prepare(path, inputs, mode, resume_hint, {**recorded, "policy": policy_process})
        folder = RunFolder(path, rows, resume_hint)
        try:
            yield folder
        finally:
            folder.close()


@contextmanager
def _exclusive_lock(path: Path) -> Iterator[None]:
    lock = (path / LOCK_FILE).open("a+")
    try:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            lock.seek(0)
            holder = lock.read().strip() or "another process"
            raise UserError(
                f"{path} is being written by {holder}; wait for it to finish, or choose "
                "another --out"
            ) from None
        lock.seek(0)
        lock.truncate()
        lock.write(f"process {os.getpid()} ({' '.join(sys.argv[:1] + sys.argv[1:3])} ...)\n")
        lock.flush()
        yield
        (path / LOCK_FILE).unlink(missing_ok=True)  # still held: a run that ended normally
    finally:
        lock.close()  # closing the descriptor releases the flock


def _prepare(
    path: Path,
    inputs: dict,
    mode: FolderMode,
    resume_hint: str,
    recorded: dict,
) -> list[TrialRecord]:
    trials_path, run_path = path / TRIALS_FILE, path / RUN_FILE
    has_rows = trials_path.is_file() and trials_path.stat().st_size > 0
    if mode is FolderMode.OVERWRITE:
        for name in _RUN_OUTPUTS:
            (path / name).unlink(missing_ok=True)
        has_rows = False
    elif has_rows and mode is FolderMode.NEW:
        count = len(parse_lines(trials_path.read_bytes(), trials_path).rows)
        raise UserError(
            f"{path} already holds {count} trial rows; continue that run with --resume, "
            "replace its rows with --overwrite, or choose another --out"
        )
    if mode is FolderMode.RESUME and (has_rows or run_path.is_file()):
        record = _check_recorded_inputs(run_path, inputs)
        if record["inputs"] != inputs:  # a longer trial list: the run is extended
            record.update(inputs=inputs, command=recorded["command"])
            write_text_atomically(run_path, json.dumps(record, indent=1) + "\n")
        return _read_rows_for_resume(path)
    record = {
        "format": RUN_FORMAT,
        "inputs": inputs,
        "calibration": recorded["calibration"],
        "provenance": provenance(),
        "command": recorded["command"],
        "policy_process": recorded["policy"],
        "policy_spec": recorded["policy_spec"],
    }
    write_text_atomically(run_path, json.dumps(record, indent=1) + "\n")
    trials_path.touch()
    return []


def _check_recorded_inputs(run_path: Path, inputs: dict) -> dict:
    """The recorded ``run.json``, when its inputs equal ``inputs`` or differ only in a trial
    list that ``inputs`` extends (every recorded trial, with its seed, is still asked for:
    ``--trials`` raised on the same run); a UserError naming the differences otherwise."""
    try:
        record = json.loads(run_path.read_text())
    except FileNotFoundError:
        raise UserError(
            f"--resume: {run_path.parent} has no {RUN_FILE}, so what its rows were run with "
            "is unknown; re-run it with --overwrite, or choose another --out"
        ) from None
    except (OSError, json.JSONDecodeError) as error:
        raise UserError(f"--resume: cannot read {run_path}: {error}") from None
    if record.get("format") != RUN_FORMAT:
        raise UserError(
            f"--resume: {run_path} has format {record.get('format')!r}, this simgrasp writes "
            f"{RUN_FORMAT}; re-run it with --overwrite, or choose another --out"
        )
    differences = input_differences(record["inputs"], inputs)
    if differences and not _extends(record["inputs"], inputs):
        raise UserError(
            f"--resume: this command differs from the run in {run_path.parent}: "
            + "; ".join(differences)
            + ". Resume with the run's own arguments, or choose another --out"
        )
    return record


def _extends(recorded: dict, requested: dict) -> bool:
    """Whether ``requested`` is ``recorded`` with more trials: the same inputs but for a
    trial list holding every recorded key (``[object, trial, seed]``, or a clutter scene's
    ``[id, seed, [objects]]``; compared as their JSON text, nested lists included)."""
    others_equal = {k: v for k, v in recorded.items() if k != "trials"} == {
        k: v for k, v in requested.items() if k != "trials"
    }
    old, new = recorded.get("trials") or [], requested.get("trials") or []
    return others_equal and {json.dumps(t) for t in old} <= {json.dumps(t) for t in new}


def _read_rows_for_resume(path: Path) -> list[TrialRecord]:
    """The rows a resume keeps, checked as every reader checks them
    (:func:`~simgrasp.analysis.run_rows.read_run_rows`), the last line repaired: a torn one
    cut off (its trial runs again), an unterminated row given its newline (never appended
    to)."""
    trials_path = path / TRIALS_FILE
    rows = read_run_rows(path)
    if rows.torn_offset is not None:
        with trials_path.open("r+b") as f:
            f.truncate(rows.torn_offset)
        print(
            f"simgrasp: warning: {trials_path}:{rows.torn_line}: dropped a torn last line "
            "(the run stopped while writing it); that trial is run again",
            file=sys.stderr,
        )
    elif rows.unterminated:
        with trials_path.open("ab") as f:
            f.write(b"\n")
            f.flush()
            os.fsync(f.fileno())
    return rows.records
