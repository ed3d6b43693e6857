"""The shared-context renderer against ``mujoco.Renderer``: the same images, bit for bit."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from simgrasp.control import build_arm_world
from simgrasp.objects.library import load_library
from simgrasp.sim.offscreen import OffscreenRenderer
from simgrasp.sim.robot import HEAD_CAMERA

pytestmark = pytest.mark.sim  # every test here drives MuJoCo


def _reference_images(model, data, size: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """RGB, depth and segmentation from three ``mujoco.Renderer`` passes."""
    with mujoco.Renderer(model, height=size, width=size) as renderer:
        renderer.update_scene(data, camera=HEAD_CAMERA)
        rgb = renderer.render().copy()
        renderer.enable_depth_rendering()
        renderer.update_scene(data, camera=HEAD_CAMERA)
        depth = renderer.render().copy()
        renderer.enable_segmentation_rendering()
        renderer.update_scene(data, camera=HEAD_CAMERA)
        segmentation = renderer.render().copy()
    return rgb, depth, segmentation


@pytest.mark.parametrize("name", ["cup", "pliers"])
def test_images_equal_mujoco_renderer(name):
    asset = load_library().get(name)
    world = build_arm_world(asset)
    world.spawn_object(np.random.default_rng(0))
    size = world.config.image_size_px
    rgb, depth, segmentation = _reference_images(world.model, world.data, size)
    renderer = OffscreenRenderer(world.model, size, size)
    try:
        for _ in range(2):  # and again from the same renderer
            np.testing.assert_array_equal(renderer.rgb(world.data, HEAD_CAMERA), rgb)
            ours_depth, ours_segmentation = renderer.depth_and_segmentation(world.data, HEAD_CAMERA)
            np.testing.assert_array_equal(ours_depth, depth)
            np.testing.assert_array_equal(ours_segmentation, segmentation)
    finally:
        renderer.close()
    geoms = segmentation[..., 0][segmentation[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM)]
    assert np.any(world.model.geom_bodyid[geoms] == world.objects[0].body_id)  # object seen


def test_renderers_of_two_models_coexist():
    library = load_library()
    worlds = [build_arm_world(library.get(n)) for n in ("banana", "wrench")]
    size = worlds[0].config.image_size_px
    renderers = [OffscreenRenderer(w.model, size, size) for w in worlds]
    try:
        first = [r.rgb(w.data, HEAD_CAMERA) for r, w in zip(renderers, worlds, strict=True)]
        renderers[0].close()
        again = renderers[1].rgb(worlds[1].data, HEAD_CAMERA)
    finally:
        for r in renderers:
            r.close()
    np.testing.assert_array_equal(again, first[1])
    assert not np.array_equal(first[0], first[1])


def test_an_image_larger_than_the_buffer_is_refused():
    world = build_arm_world(None)
    with pytest.raises(ValueError, match="off-screen buffer"):
        OffscreenRenderer(world.model, 4096, 4096)


def test_a_closed_renderer_refuses_to_draw():
    world = build_arm_world(None)
    renderer = OffscreenRenderer(world.model, 64, 64)
    renderer.close()
    with pytest.raises(RuntimeError, match="closed"):
        renderer.rgb(world.data, HEAD_CAMERA)
