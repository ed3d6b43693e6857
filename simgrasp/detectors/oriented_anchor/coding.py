"""Offsets between grasp rectangles and their anchors (paper, Eq. 1 and 2).

``t = ((x - xa)/wa, (y - ya)/ha, log(w/wa), log(h/ha), wrap(theta - theta_a)/(90/k)) / std``
with ``wrap`` = :func:`simgrasp.grasp.wrap_angle_deg` (the angle difference is taken modulo
180 degrees, so a GT at 89 deg and an anchor at -67.5 deg differ by -23.5 deg, not 156.5).
``std`` is the optional target standardisation (the authors' 0.1, 0.1, 0.2, 0.2, 0.2; all ones
means none); it is stored in the checkpoint with the rest of :class:`DetectorConfig`.

Invariant (round trip): ``decode(encode(r, a), a) == r`` with ``theta`` wrapped to
``[-90, 90)``, for any rectangles ``r`` with positive sides; and ``encode(decode(t, a), a) == t``
whenever the decoded angle offset ``t_theta * std_theta * 90/k`` lies in ``[-90, 90)``.
All arrays are numpy ``float64``: targets are data, computed on the CPU beside the network.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simgrasp.grasp.rectangle import wrap_angle_deg

#: The authors' offset standardisation (x, y, w, h, theta).
PAPER_OFFSET_STD = (0.1, 0.1, 0.2, 0.2, 0.2)


@dataclass(frozen=True)
class OffsetCoder:
    """Encode/decode grasp rectangles ``(N, 5)`` relative to anchors ``(N, 5)`` (row-paired)."""

    k: int
    std: tuple[float, float, float, float, float] = PAPER_OFFSET_STD

    @property
    def angle_unit_deg(self) -> float:
        """The angle offset's unit, ``90 / k`` [deg]."""
        return 90.0 / self.k

    def encode(self, rects: np.ndarray, anchors: np.ndarray) -> np.ndarray:
        """Offsets ``(N, 5)`` that turn ``anchors`` into ``rects`` (Eq. 2, standardised)."""
        r = np.asarray(rects, dtype=np.float64).reshape(-1, 5)
        a = np.asarray(anchors, dtype=np.float64).reshape(-1, 5)
        t = np.column_stack(
            [
                (r[:, 0] - a[:, 0]) / a[:, 2],
                (r[:, 1] - a[:, 1]) / a[:, 3],
                np.log(r[:, 2] / a[:, 2]),
                np.log(r[:, 3] / a[:, 3]),
                np.atleast_1d(wrap_angle_deg(r[:, 4] - a[:, 4])) / self.angle_unit_deg,
            ]
        )
        return t / np.asarray(self.std)

    def decode(self, offsets: np.ndarray, anchors: np.ndarray) -> np.ndarray:
        """Rectangles ``(N, 5)`` from standardised ``offsets`` and their ``anchors`` (Eq. 1)."""
        t = np.asarray(offsets, dtype=np.float64).reshape(-1, 5) * np.asarray(self.std)
        a = np.asarray(anchors, dtype=np.float64).reshape(-1, 5)
        return np.column_stack(
            [
                a[:, 0] + t[:, 0] * a[:, 2],
                a[:, 1] + t[:, 1] * a[:, 3],
                a[:, 2] * np.exp(t[:, 2]),
                a[:, 3] * np.exp(t[:, 3]),
                np.atleast_1d(wrap_angle_deg(a[:, 4] + t[:, 4] * self.angle_unit_deg)),
            ]
        )
