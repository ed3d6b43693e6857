"""Off-screen rendering of a model's scenes, sharing one OpenGL context per process.

``mujoco.Renderer`` opens an OpenGL context per instance, and the first ``MjrContext`` made
in a fresh context costs about 95 ms here (Mesa compiles its shaders); every world builds a
renderer, so a run paid that once per object. :class:`OffscreenRenderer` makes its
``MjrContext`` in the process's one shared context instead (about 10 ms after the first),
and renders depth and geom segmentation in one pass: MuJoCo's own renderer draws both with
the same flags (segment colours on, for precise far depth), so one ``mjr_render`` followed
by one ``mjr_readPixels`` of the colour and depth buffers gives exactly the two images that
two renders gave. The images equal ``mujoco.Renderer``'s bit for bit (tested).

Frames: images are rows top to bottom (OpenGL's bottom-up buffer is flipped); depth is
the distance along the camera's optical axis [m].
"""

from __future__ import annotations

import mujoco
import numpy as np

#: MuJoCo's default font scale for the renderer's (unused) text.
_FONT_SCALE = mujoco.mjtFontScale.mjFONTSCALE_150.value
#: Most geoms one scene can hold (``mujoco.Renderer``'s default).
_MAX_GEOM = 10000

_shared_context: mujoco.GLContext | None = None


def shared_gl_context() -> mujoco.GLContext:
    """This process's OpenGL context (made current), created on first use and kept until
    the process ends. Renderers draw into their own off-screen framebuffers, so the
    context's own surface size does not matter."""
    global _shared_context
    if _shared_context is None:
        backend = mujoco.GLContext
        if isinstance(backend, type):  # kept to the process's end: no freeing in __del__,
            # which would also print a second error when the backend fails to start
            backend = type(f"Process{backend.__name__}", (backend,), {"__del__": _keep})
        _shared_context = backend(64, 64)
    _shared_context.make_current()
    return _shared_context


def _keep(context: object) -> None:
    del context


class OffscreenRenderer:
    """Renders ``width`` x ``height`` pixel images of one model's scenes from its cameras.

    Raises ValueError if the size exceeds the model's off-screen buffer
    (``<visual><global offwidth offheight>``). Call :meth:`close` when done.
    """

    def __init__(self, model: mujoco.MjModel, height: int, width: int) -> None:
        if width > model.vis.global_.offwidth or height > model.vis.global_.offheight:
            raise ValueError(
                f"a {width} x {height} image exceeds the model's off-screen buffer "
                f"({model.vis.global_.offwidth} x {model.vis.global_.offheight})"
            )
        self.model = model
        self.height, self.width = int(height), int(width)
        self._scene = mujoco.MjvScene(model=model, maxgeom=_MAX_GEOM)
        self._option = mujoco.MjvOption()
        self._rect = mujoco.MjrRect(0, 0, self.width, self.height)
        self._gl = shared_gl_context()
        self._context: mujoco.MjrContext | None = mujoco.MjrContext(model, _FONT_SCALE)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN.value, self._context)
        self._context.readDepthMap = mujoco.mjtDepthMap.mjDEPTH_ZEROFAR

    def rgb(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        """``(H, W, 3)`` uint8 colour image of ``data`` seen from the named ``camera``."""
        self._draw(data, camera, segmented=False)
        rgb = np.empty((self.height, self.width, 3), dtype=np.uint8)
        mujoco.mjr_readPixels(rgb, None, self._rect, self._live_context())
        return np.flipud(rgb).copy()

    def depth_and_segmentation(
        self, data: mujoco.MjData, camera: str
    ) -> tuple[np.ndarray, np.ndarray]:
        """Depth ``(H, W)`` float32 [m] and segmentation ``(H, W, 2)`` int32 (object id,
        ``mjtObj`` type; -1 for the background) of ``data`` from the named ``camera``, from
        one render."""
        self._draw(data, camera, segmented=True)
        colours = np.empty((self.height, self.width, 3), dtype=np.uint8)
        depth_buffer = np.empty((self.height, self.width), dtype=np.float32)
        mujoco.mjr_readPixels(colours, depth_buffer, self._rect, self._live_context())
        depth = self._metric_depth(depth_buffer)
        return np.flipud(depth).copy(), np.flipud(self._segment_ids(colours)).copy()

    def _draw(self, data: mujoco.MjData, camera: str, segmented: bool) -> None:
        camera_id = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        if camera_id < 0:
            raise KeyError(f"no camera named {camera!r} in the model")
        view = mujoco.MjvCamera()
        view.type = mujoco.mjtCamera.mjCAMERA_FIXED
        view.fixedcamid = camera_id
        mujoco.mjv_updateScene(
            self.model,
            data,
            self._option,
            None,
            view,
            mujoco.mjtCatBit.mjCAT_ALL.value,
            self._scene,
        )
        flags = self._scene.flags.copy()
        if segmented:
            self._scene.flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = True
            self._scene.flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = True
        try:
            self._gl.make_current()
            mujoco.mjr_render(self._rect, self._scene, self._live_context())
        finally:
            np.copyto(self._scene.flags, flags)

    def _metric_depth(self, buffer: np.ndarray) -> np.ndarray:
        """Distances [m] from the reverse-Z depth buffer of a perspective camera, computed as
        ``mujoco.Renderer`` does (float32 planes, float64 arithmetic, float32 result)."""
        extent = self.model.stat.extent
        znear = np.float32(self.model.vis.map.znear * extent)
        zfar = np.float32(self.model.vis.map.zfar * extent)
        c_coef = -(zfar + znear) / (zfar - znear)
        d_coef = -(np.float32(2) * zfar * znear) / (zfar - znear)
        c_coef = np.float32(-0.5) * c_coef - np.float32(0.5)
        d_coef = np.float32(-0.5) * d_coef
        return (d_coef / (buffer.astype(np.float64) + c_coef)).astype(np.float32)

    def _segment_ids(self, colours: np.ndarray) -> np.ndarray:
        """(object id, object type) of each pixel from its segment colour."""
        colour = colours.astype(np.uint32)
        segment = colour[..., 0] + colour[..., 1] * (2**8) + colour[..., 2] * (2**16)
        n = self._scene.ngeom
        table = np.full((n + 1, 2), -1, dtype=np.int32)
        for geom in self._scene.geoms[:n]:
            if geom.segid != -1:
                table[geom.segid + 1] = (geom.objid, geom.objtype)
        return table[segment]

    def _live_context(self) -> mujoco.MjrContext:
        if self._context is None:
            raise RuntimeError("the renderer was closed")
        return self._context

    def close(self) -> None:
        """Free the model's rendering context (the shared OpenGL context stays)."""
        if self._context is not None:
            self._gl.make_current()
            self._context.free()
            self._context = None
