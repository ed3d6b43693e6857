"""The policy process's replies: a round trip for every kind, and nothing else is read (no
pickle ever reaches the trial's process)."""

from __future__ import annotations

import io
import pickle
import re

import numpy as np
import pytest

from simgrasp.grasp.pose import GraspPoses
from simgrasp.grasp.rectangle import Detections
from simgrasp.policies.wire import (
    MAX_TEXT_CHARS,
    WireError,
    decode_reply,
    encode_error,
    encode_output,
    encode_ready,
)


def test_detections_and_grasp_poses_round_trip_exactly():
    detections = Detections(np.array([[10, 20, 30, 8, -45.5], [1, 2, 3, 4, 89.9]]), [0.2, 0.9])
    back = decode_reply(encode_output(detections)).output
    assert isinstance(back, Detections)
    assert np.array_equal(back.rects, detections.rects)
    assert np.array_equal(back.scores, detections.scores)
    poses = GraspPoses(
        position_m=np.array([[0.1, 0.0, 0.5]]),
        approach=np.array([[0.0, 0.0, 1.0]]),
        jaw_axis=np.array([[1.0, 0.0, 0.0]]),
        opening_m=np.array([0.04]),
        scores=np.array([0.7]),
    )
    back_poses = decode_reply(encode_output(poses)).output
    assert isinstance(back_poses, GraspPoses)
    for name in ("position_m", "approach", "jaw_axis", "opening_m", "scores"):
        assert np.array_equal(getattr(back_poses, name), getattr(poses, name))
    assert len(decode_reply(encode_output(Detections.empty())).output) == 0


def test_ready_and_error_replies_round_trip():
    ready = decode_reply(encode_ready("my-policy", privileged=True))
    assert (ready.kind, ready.text, ready.privileged) == ("ready", "my-policy", True)
    error = decode_reply(encode_error("ValueError: bad", user_error=True))
    assert (error.kind, error.text, error.user_error) == ("error", "ValueError: bad", True)
    assert len(decode_reply(encode_error("x" * 10_000)).text) == MAX_TEXT_CHARS


def test_an_output_of_another_type_is_an_error_reply_with_the_trial_message():
    reply = decode_reply(encode_output([1, 2, 3]))
    assert reply.kind == "error"
    assert reply.text.startswith("the policy returned list; a policy returns Detections")


def _npz(**arrays) -> bytes:
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    return buffer.getvalue()


def _npz_compressed(**arrays) -> bytes:  # a zip bomb would be compressed
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays)
    return buffer.getvalue()


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (b"not an archive", "unreadable reply"),
        (_npz_compressed(header=np.array('{"kind": "error", "text": "x"}')), "compressed member"),
        (pickle.dumps(Detections.empty()), "unreadable reply"),  # a pickle is never loaded
        (_npz(header=np.array([{"kind": "ready"}], dtype=object)), "unreadable reply"),
        (_npz(header=np.array('{"kind": "launch"}')), "unknown kind 'launch'"),
        (_npz(header=np.array('["kind"]')), "without a header"),
        (
            _npz(header=np.array('{"kind": "output", "output": "detections"}'), rects=np.ones(5)),
            "arrays ['rects']",
        ),
        (
            _npz(
                header=np.array('{"kind": "output", "output": "detections"}'),
                rects=np.ones((2, 5)),
                scores=np.ones(3),
            ),
            "malformed detections (2 rectangles but 3 scores)",
        ),
        (
            _npz(
                header=np.array('{"kind": "output", "output": "detections"}'),
                rects=np.ones((1, 5), np.float32),
                scores=np.ones(1),
            ),
            "not float64",
        ),
    ],
)
def test_anything_else_is_refused(data, message):
    with pytest.raises(WireError, match=re.escape(message)):
        decode_reply(data)
