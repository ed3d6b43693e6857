"""Pictures of trials: grasps drawn on the detector input, and side-camera videos.

Grasps are drawn as in the paper's Fig. 6: the two jaw edges (the plates, where the fingers
close, i.e. the rectangle's h edges) in one colour and the two opening edges (w edges) in
another; the executed grasp thick with its score, the other candidates above 0.5 thin and
faint. A trial's picture (:func:`trial_picture`) puts the RGB view and the sensed depth side
by side with the outcome written beneath, whatever the outcome.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import imageio.v2 as imageio
import mujoco
import numpy as np

from simgrasp.grasp.rectangle import rectangle_corners
from simgrasp.grasp.selection import CANDIDATE_SCORE
from simgrasp.sim.camera import open_renderer

#: RGB colours: finger plates (h edges) red, opening edges (w edges) yellow.
PLATE_RGB = (230, 30, 30)
OPENING_RGB = (255, 215, 0)
#: At most this many candidates are drawn besides the chosen one (highest scores first).
MAX_DRAWN = 15
#: How much of the other candidates' colour shows over the image (the chosen one: all).
FAINT = 0.45
#: Height of the caption bar under a trial's picture [px].
CAPTION_PX = 28


def draw_grasps(image: np.ndarray, rects: np.ndarray, chosen: int | None = None) -> np.ndarray:
    """A copy of ``image (H, W, 3) uint8`` with rectangles ``(N, 5)`` [px, deg] drawn: the
    chosen one thick, the others thin and faint (blended by :data:`FAINT`).

    ``rects`` are taken in descending score order; only the first :data:`MAX_DRAWN` and the
    chosen one are drawn.
    """
    canvas = np.ascontiguousarray(image.copy())
    corners_all = rectangle_corners(rects)
    faint = [c for i, c in enumerate(corners_all) if i < MAX_DRAWN and i != chosen]
    if faint:
        others = canvas.copy()
        for corners in faint:
            _draw_edges(others, corners, 1)
        canvas = cv2.addWeighted(others, FAINT, canvas, 1.0 - FAINT, 0.0)
    if chosen is not None:
        _draw_edges(canvas, corners_all[chosen], 3)
    return canvas


def _draw_edges(canvas: np.ndarray, corners: np.ndarray, thickness: int) -> None:
    p = np.round(corners).astype(int)
    for a, b, colour in (
        (0, 1, OPENING_RGB),
        (1, 2, PLATE_RGB),
        (2, 3, OPENING_RGB),
        (3, 0, PLATE_RGB),
    ):
        cv2.line(canvas, tuple(p[a]), tuple(p[b]), colour, thickness, cv2.LINE_AA)


def depth_picture(depth_m: np.ndarray) -> np.ndarray:
    """Depth ``(H, W)`` [m] as an RGB image: near bright, far dark over the view's own range;
    missing readings (NaN, 0) black."""
    valid = np.isfinite(depth_m) & (depth_m > 0)
    grey = np.zeros(depth_m.shape, np.uint8)
    if valid.any():
        near, far = np.percentile(depth_m[valid], [1, 99])
        scaled = (far - np.clip(depth_m, near, far)) / max(far - near, 1e-6)
        grey = np.where(valid, 40 + 215 * scaled, 0).astype(np.uint8)
    coloured = cv2.applyColorMap(grey, cv2.COLORMAP_VIRIDIS)[..., ::-1]
    coloured[~valid] = 0
    return np.ascontiguousarray(coloured)


def trial_picture(
    rgb: np.ndarray,
    depth_m: np.ndarray | None,
    rects: np.ndarray,
    scores: np.ndarray,
    chosen: int | None,
    caption: str,
) -> np.ndarray:
    """A trial's picture: the RGB view ``(H, W, 3)`` with the candidates above
    :data:`~simgrasp.grasp.selection.CANDIDATE_SCORE` and the
    chosen rectangle (its score beside it), the sensed depth ``(H, W)`` [m] beside it with
    the chosen rectangle too (black where none was sensed, or all black without depth), and
    ``caption`` (the outcome) in a bar beneath: ``(H + CAPTION_PX, 2 W, 3)`` uint8."""
    shown = np.flatnonzero(scores > CANDIDATE_SCORE)
    if chosen is not None:
        shown = np.union1d(shown, [chosen])
    order = shown[np.argsort(-scores[shown], kind="stable")] if len(shown) else shown
    position = int(np.flatnonzero(order == chosen)[0]) if chosen is not None else None
    left = draw_grasps(rgb, rects[order], position)
    right = np.zeros_like(rgb) if depth_m is None else depth_picture(depth_m)
    if chosen is not None:
        right = draw_grasps(right, rects[[chosen]], 0)
        x, y = np.round(rects[chosen, :2]).astype(int)
        cv2.putText(left, f"{scores[chosen]:.2f}", (x + 6, y - 6), cv2.FONT_HERSHEY_SIMPLEX,
                    0.5, (255, 255, 255), 1, cv2.LINE_AA)  # fmt: skip
    bar = np.full((CAPTION_PX, 2 * rgb.shape[1], 3), 24, np.uint8)
    cv2.putText(bar, caption, (6, CAPTION_PX - 9), cv2.FONT_HERSHEY_SIMPLEX, 0.5,
                (255, 255, 255), 1, cv2.LINE_AA)  # fmt: skip
    return np.vstack([np.hstack([left, right]), bar])


class VideoRecorder:
    """Collects frames from a camera at a fixed rate of simulated time; writes an MP4."""

    def __init__(
        self, model: mujoco.MjModel, camera: str, fps: int = 25, width: int = 480, height: int = 360
    ) -> None:
        self.camera = camera
        self.period_s = 1.0 / fps
        self.fps = fps
        self._renderer = open_renderer(model, height=height, width=width)
        self._next_s = 0.0
        self.frames: list[np.ndarray] = []

    def __call__(self, world, phase: str) -> None:
        """The execution recorder callback: grab a frame when its time has come."""
        del phase
        if world.data.time + 1e-9 >= self._next_s:
            self.frames.append(self._renderer.rgb(world.data, self.camera))
            self._next_s = world.data.time + self.period_s

    def save(self, path: Path) -> None:
        if self.frames:
            imageio.mimwrite(
                path,
                # imageio's stub asks for an invariant List[ArrayLike]; its docs: any sequence
                # of arrays, which a list[np.ndarray] is.
                self.frames,  # type: ignore[arg-type]
                fps=self.fps,
                macro_block_size=8,
            )
        self.frames = []

    def close(self) -> None:
        self._renderer.close()
