"""Anchors no label speaks for, left out of hard negative mining (``--unlabelled ignored``).

The paper mines its negatives among every anchor that matches no ground truth. That assumes
the graspable rectangles cover an image's grasps, as Cornell's hand labels roughly do for one
object. A simulated clutter image labels about 20 candidates over 2 to 6 objects, each verified
in the scene, so most graspable places on its objects carry no label, and mining punishes the
network exactly where it is right: a fine-tune on such images lowered every score (the
shipped detector's median top-1 0.83 became 0.62 on held-out clutter images,
``results/clutter_pilot/scores.md``).

With ``ignored``, an anchor may be a negative only where the image says something about it:
its cell shows no object (table, or the zero border of an augmented crop: no pixel of the cell
is in the object mask of :mod:`simgrasp.data.object_mask`), or its cell holds the centre of a
label, graspable or verified ungraspable (``cpos`` / ``cneg``), so the other angles at a
labelled place and the failed grasps across touching objects still teach. Anchors in cells
that show an object and hold no label are neither positive nor negative.
"""

from __future__ import annotations

import numpy as np

from simgrasp.detectors.oriented_anchor.anchors import AnchorGrid


def object_cells(grid: AnchorGrid, object_pixels: np.ndarray) -> np.ndarray:
    """``(B, cells) bool``: the cells holding at least one object pixel of
    ``object_pixels (B, S, S)`` (row-major, as :meth:`AnchorGrid.cell_index`)."""
    rows, cols = grid.grid_hw
    s = grid.stride_px
    b = object_pixels.shape[0]
    covered = np.zeros((b, rows * s, cols * s), dtype=bool)
    h, w = min(rows * s, object_pixels.shape[1]), min(cols * s, object_pixels.shape[2])
    covered[:, :h, :w] = object_pixels[:, :h, :w]
    return covered.reshape(b, rows, s, cols, s).any(axis=(2, 4)).reshape(b, rows * cols)


def labelled_cells(
    grid: AnchorGrid, rects: np.ndarray, rect_image: np.ndarray, num_images: int
) -> np.ndarray:
    """``(B, cells) bool``: the cells holding the centre of one of ``rects (N, 5)`` of image
    ``rect_image (N,)``."""
    out = np.zeros((num_images, grid.num_cells), dtype=bool)
    cell = grid.cell_index(np.asarray(rects, dtype=np.float64).reshape(-1, 5)[:, :2])
    inside = cell >= 0
    out[np.asarray(rect_image, dtype=np.int64)[inside], cell[inside]] = True
    return out


def negative_candidates(
    grid: AnchorGrid,
    object_pixels: np.ndarray,
    label_rects: np.ndarray,
    label_image: np.ndarray,
) -> np.ndarray:
    """``(B, A) bool``, anchor order of the head: the anchors whose cell shows no object or
    holds a label's centre (``label_rects (N, 5)``, graspable and ungraspable alike, of image
    ``label_image (N,)``), the only ones ``ignored`` lets hard negative mining choose."""
    num_images = object_pixels.shape[0]
    cells = ~object_cells(grid, object_pixels) | labelled_cells(
        grid, label_rects, label_image, num_images
    )
    return np.repeat(cells, grid.k, axis=1)
