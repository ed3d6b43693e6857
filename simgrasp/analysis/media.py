"""Pictures of trials: grasps drawn on the detector input, and side-camera videos.

Grasps are drawn as in the paper's Fig. 6: the two jaw edges (the plates, where the fingers
close, i.e. the rectangle's h edges) in one colour and the two opening edges (w edges) in
another; the executed grasp thick, the other candidates above 0.5 thin.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import imageio.v2 as imageio
import mujoco
import numpy as np

from simgrasp.grasp.rectangle import rectangle_corners
from simgrasp.sim.camera import open_renderer

#: RGB colours: finger plates (h edges) red, opening edges (w edges) yellow.
PLATE_RGB = (230, 30, 30)
OPENING_RGB = (255, 215, 0)
#: At most this many candidates are drawn besides the chosen one (highest scores first).
MAX_DRAWN = 15


def draw_grasps(image: np.ndarray, rects: np.ndarray, chosen: int | None = None) -> np.ndarray:
    """A copy of ``image (H, W, 3) uint8`` with rectangles ``(N, 5)`` drawn; ``chosen`` thick.

    ``rects`` are taken in descending score order; only the first :data:`MAX_DRAWN` and the
    chosen one are drawn.
    """
    canvas = np.ascontiguousarray(image.copy())
    for i, corners in enumerate(rectangle_corners(rects)):
        if i >= MAX_DRAWN and i != chosen:
            continue
        thickness = 2 if i == chosen else 1
        p = np.round(corners).astype(int)
        for a, b, colour in (
            (0, 1, OPENING_RGB),
            (1, 2, PLATE_RGB),
            (2, 3, OPENING_RGB),
            (3, 0, PLATE_RGB),
        ):
            cv2.line(canvas, tuple(p[a]), tuple(p[b]), colour, thickness, cv2.LINE_AA)
    return canvas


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
