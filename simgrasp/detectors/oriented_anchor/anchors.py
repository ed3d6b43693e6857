"""Oriented anchor boxes (paper, Section III.B): k square anchors per cell of the feature grid.

Pixel convention: pixel (i, j) has its centre at image coordinates (x=j, y=i), so an image
covers ``[-0.5, W - 0.5] x [-0.5, H - 0.5]``. Cell (row, col) of a grid with stride ``s``
covers ``x in [col s - 0.5, (col + 1) s - 0.5)`` (likewise y); its anchors are centred at
``(col s + (s - 1) / 2, row s + (s - 1) / 2)``.

Anchor order, used by the head's output too: ``index = (row * grid_w + col) * k + a``, angle
``a`` varying fastest. Angles tile ``[-90, 90)`` at ``180/k`` spacing, centred in their bins:
``theta_a = -90 + (a + 1/2) 180 / k`` (k = 4: -67.5, -22.5, 22.5, 67.5; no duplicate at +-90).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simgrasp.grasp.rectangle import wrap_angle_deg


def anchor_angles_deg(k: int) -> np.ndarray:
    """``(k,)`` anchor angles [deg]: ``-90 + (a + 1/2) * 180 / k``."""
    return -90.0 + (np.arange(k) + 0.5) * (180.0 / k)


def angle_bin(theta_deg: np.ndarray, k: int) -> np.ndarray:
    """Index ``(N,)`` of the anchor angle bin ``[theta_a - 90/k, theta_a + 90/k)`` holding theta.

    The bins are half-open, so an angle exactly between two anchors belongs to the one with
    the larger angle (the Angle Matching tie rule).
    """
    theta = np.atleast_1d(wrap_angle_deg(theta_deg))
    return np.minimum(np.floor((theta + 90.0) * (k / 180.0)).astype(np.int64), k - 1)


@dataclass(frozen=True)
class AnchorGrid:
    """The anchors of one feature map.

    Attributes:
        grid_hw: feature map size ``(rows, cols)``.
        stride_px: cell size [px] (16 for C4, 32 for C5).
        size_px: side of the square anchors [px] (1.5 x stride in the paper: 24 or 48).
        k: anchors (angles) per cell.
    """

    grid_hw: tuple[int, int]
    stride_px: int
    size_px: float
    k: int

    @property
    def num_cells(self) -> int:
        return self.grid_hw[0] * self.grid_hw[1]

    @property
    def num_anchors(self) -> int:
        return self.num_cells * self.k

    def cell_centres(self) -> np.ndarray:
        """``(num_cells, 2)`` cell centres ``(x, y)`` [px], row-major."""
        rows, cols = np.meshgrid(
            np.arange(self.grid_hw[0]), np.arange(self.grid_hw[1]), indexing="ij"
        )
        offset = (self.stride_px - 1) / 2.0
        return np.column_stack([cols.ravel(), rows.ravel()]) * float(self.stride_px) + offset

    def rects(self) -> np.ndarray:
        """``(num_anchors, 5)`` anchors ``(x, y, w, h, theta_deg)`` in the order of the head."""
        centres = np.repeat(self.cell_centres(), self.k, axis=0)
        angles = np.tile(anchor_angles_deg(self.k), self.num_cells)
        sizes = np.full(self.num_anchors, float(self.size_px))
        return np.column_stack([centres, sizes, sizes, angles])

    def cell_index(self, xy: np.ndarray) -> np.ndarray:
        """Flat cell index ``(N,)`` (``row * cols + col``) of points ``xy (N, 2)``; -1 outside."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        col = np.floor((xy[:, 0] + 0.5) / self.stride_px).astype(np.int64)
        row = np.floor((xy[:, 1] + 0.5) / self.stride_px).astype(np.int64)
        inside = (col >= 0) & (col < self.grid_hw[1]) & (row >= 0) & (row < self.grid_hw[0])
        return np.where(inside, row * self.grid_hw[1] + col, -1)
