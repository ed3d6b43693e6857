"""What a policy process sends back to the trial: plain bytes, never a pickle.

The trial's process must not unpickle anything an untrusted policy process writes (a pickle
runs code when it is loaded), so each reply is an ``.npz`` archive of plain arrays read with
``allow_pickle=False``: a ``header`` (a JSON string: the reply's ``kind`` and its fields)
and, for an output, its numeric arrays. The decoded arrays are built back into
:class:`~simgrasp.grasp.rectangle.Detections` or :class:`~simgrasp.grasp.pose.GraspPoses`
here, in the trial's process, so their own checks run on every reply.

Invariant: ``decode_reply(encode_output(out))`` equals ``out`` (same class, same arrays in
float64); ``decode_reply(encode_error(text))`` and ``decode_reply(encode_ready(name, p))``
return the :class:`Reply` holding what was encoded.
"""

from __future__ import annotations

import io
import json
import zipfile
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from simgrasp.grasp.pose import GraspPoses
from simgrasp.grasp.rectangle import Detections

#: The arrays of each output class, in the order its constructor takes them.
_OUTPUT_ARRAYS: dict[str, tuple[type, tuple[str, ...]]] = {
    "detections": (Detections, tuple(f.name for f in fields(Detections))),
    "poses": (GraspPoses, tuple(f.name for f in fields(GraspPoses))),
}
#: Longest text a reply carries (an error message, a policy name) [characters].
MAX_TEXT_CHARS = 2000


class WireError(ValueError):
    """A reply that is not one :func:`decode_reply` can read (a damaged or hostile process)."""


@dataclass(frozen=True)
class Reply:
    """A decoded reply.

    Attributes:
        kind: ``ready`` (the policy was built), ``output`` (a call's result) or ``error``.
        output: the call's Detections or GraspPoses (``kind == "output"``).
        text: the policy's name (``ready``) or the error message (``error``).
        privileged: whether the built policy declares ``privileged = True`` (``ready``).
        user_error: the error is a one-line message meant for the user as it is (``error``).
    """

    kind: str
    output: Detections | GraspPoses | None = None
    text: str = ""
    privileged: bool = False
    user_error: bool = False


def _pack(header: dict[str, Any], arrays: dict[str, np.ndarray] | None = None) -> bytes:
    buffer = io.BytesIO()
    contents = {"header": np.array(json.dumps(header)), **(arrays or {})}
    np.savez(buffer, allow_pickle=False, **contents)
    return buffer.getvalue()


def encode_ready(name: str, privileged: bool) -> bytes:
    """The reply that says the policy was built: its ``name`` and whether it is privileged."""
    return _pack({"kind": "ready", "text": str(name), "privileged": bool(privileged)})


def encode_error(text: str, user_error: bool = False) -> bytes:
    """The reply of a call (or a build) that raised: its one-line message."""
    return _pack({"kind": "error", "text": str(text)[:MAX_TEXT_CHARS], "user_error": user_error})


def encode_output(output: object) -> bytes:
    """The reply of a call that returned ``output``; an error reply when ``output`` is neither
    Detections nor GraspPoses (the same message a policy in the trial's process gets)."""
    for kind, (cls, names) in _OUTPUT_ARRAYS.items():
        if isinstance(output, cls):
            arrays = {n: np.asarray(getattr(output, n), dtype=np.float64) for n in names}
            return _pack({"kind": "output", "output": kind}, arrays)
    return encode_error(
        f"the policy returned {type(output).__name__}; a policy returns Detections "
        "(image rectangles) or GraspPoses (6-DoF grasps in the camera frame)"
    )


def decode_reply(data: bytes) -> Reply:
    """The :class:`Reply` in ``data``; a :class:`WireError` for anything else."""
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as members:  # stored, as np.savez writes
            if any(m.compress_type != zipfile.ZIP_STORED for m in members.infolist()):
                raise ValueError("a compressed member (np.savez stores them)")
        with np.load(io.BytesIO(data), allow_pickle=False) as archive:
            header = json.loads(str(archive["header"][()]))
            arrays = {name: archive[name] for name in archive.files if name != "header"}
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as error:
        raise WireError(f"the policy process sent an unreadable reply ({error})") from None
    if not isinstance(header, dict):
        raise WireError("the policy process sent a reply without a header")
    kind = header.get("kind")
    if kind == "ready":
        return Reply("ready", text=_text(header), privileged=header.get("privileged") is True)
    if kind == "error":
        return Reply("error", text=_text(header), user_error=header.get("user_error") is True)
    if kind == "output" and header.get("output") in _OUTPUT_ARRAYS:
        return Reply("output", output=_output(str(header["output"]), arrays))
    raise WireError(f"the policy process sent a reply of unknown kind {kind!r}")


def _text(header: dict[str, Any]) -> str:
    text = header.get("text")
    if not isinstance(text, str):
        raise WireError("the policy process sent a reply whose text is not a string")
    return text[:MAX_TEXT_CHARS]


def _output(kind: str, arrays: dict[str, np.ndarray]) -> Detections | GraspPoses:
    cls, names = _OUTPUT_ARRAYS[kind]
    if set(arrays) != set(names):
        raise WireError(f"the policy process sent {kind} with arrays {sorted(arrays)}")
    if any(arrays[n].dtype != np.float64 for n in names):
        raise WireError(f"the policy process sent {kind} whose arrays are not float64")
    try:
        return cls(*(arrays[n] for n in names))
    except ValueError as error:
        raise WireError(f"the policy process sent malformed {kind} ({error})") from None
