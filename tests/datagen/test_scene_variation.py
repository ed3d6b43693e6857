"""Per-image appearance: textures really reach the rendered pixels, a plain variation after a
textured one renders exactly as before, and nothing touches the geometry."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from simgrasp.cli.main import build_parser
from simgrasp.control import build_arm_world
from simgrasp.datagen.scene_variation import (
    OBJECT_PATTERNS,
    TABLE_PATTERNS,
    ModelAppearance,
    SceneVariation,
    VariationRanges,
    add_texture_bank,
    draw_variation,
)
from simgrasp.sim.camera import RGBDCamera
from simgrasp.sim.robot import HEAD_CAMERA
from simgrasp.sim.world import WorldConfig
from tests.helpers import box_asset

build_parser()  # import torch before any EGL context exists (see test_sim_dataset)

PLAIN = SceneVariation(
    object_rgba=(0.8, 0.3, 0.2, 1.0),
    table_rgba=(0.7, 0.7, 0.7, 1.0),
    key_light_shift_m=(0.0, 0.0),
    light_scale=(1.0, 1.0),
    headlight_ambient=0.25,
    camera_shift_m=(0.0, 0.0, 0.0),
    camera_rotation_vector_rad=(0.0, 0.0, 0.0),
    depth_sensor="ideal",
)

pytestmark = pytest.mark.sim  # every test here drives MuJoCo


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    asset = box_asset(tmp_path_factory.mktemp("box"), size_m=(0.12, 0.12, 0.04))
    world = build_arm_world(asset, WorldConfig(), add_texture_bank)
    world.set_object_pose(np.array([0.60, 0.25, world.table_height_m]), np.array([1, 0, 0, 0]))
    camera = RGBDCamera(world.model, HEAD_CAMERA, 320, 320)
    appearance = ModelAppearance(world.model, HEAD_CAMERA)

    def render(variation: SceneVariation):
        appearance.apply(variation)
        mujoco.mj_forward(world.model, world.data)
        return camera.capture(world.data)

    yield world, render
    camera.close()


def _luminance(frame, geom_ids) -> np.ndarray:
    """Grey levels of the pixels that show one of ``geom_ids`` (the object or the table)."""
    mask = np.isin(frame.geom_ids, list(geom_ids))
    return frame.rgb[mask].astype(np.float64).mean(axis=1)


def _spread(values: np.ndarray) -> float:
    """10th over 90th percentile: 1 for a uniform surface, lower for a pattern."""
    low, high = np.percentile(values, [10, 90])
    return float(low / high)


def test_a_checker_on_the_table_shows_its_two_grey_levels(scene):
    world, render = scene
    plain = render(PLAIN)
    checker = TABLE_PATTERNS[0]
    textured = render(dataclasses.replace(PLAIN, table_pattern=checker.name))
    table = world.table_geom_ids
    assert _spread(_luminance(plain, table)) > 0.85
    # half the tiles are (1 - contrast) as bright; shading spreads both levels a little
    assert _spread(_luminance(textured, table)) == pytest.approx(1.0 - checker.contrast, abs=0.08)


def test_an_object_pattern_shows_on_the_object_only(scene):
    world, render = scene
    plain = render(PLAIN)
    textured = render(dataclasses.replace(PLAIN, object_pattern=OBJECT_PATTERNS[0].name))
    visual = world.model.geom("object_visual").id
    shown = (plain.geom_ids == visual) & (textured.geom_ids == visual)
    # two populations: the checker's grey squares darken the diffuse light, its white ones
    # only lose the default material's stronger specular highlight
    ratio = textured.rgb[shown].sum(axis=1) / np.maximum(plain.rgb[shown].sum(axis=1), 1)
    assert np.mean(ratio < 0.7) > 0.25
    assert np.mean(ratio > 0.8) > 0.25
    table = list(world.table_geom_ids)
    shown = (plain.geom_ids == table[0]) & (textured.geom_ids == table[0])
    np.testing.assert_array_equal(plain.rgb[shown], textured.rgb[shown])


def test_appearance_changes_do_not_accumulate_or_touch_depth(scene):
    _, render = scene
    first = render(PLAIN)
    for table, obj in zip(TABLE_PATTERNS, OBJECT_PATTERNS * 2, strict=False):
        varied = render(
            dataclasses.replace(
                PLAIN,
                table_rgba=(0.2, 0.5, 0.3, 1.0),
                object_rgba=(0.1, 0.1, 0.9, 1.0),
                table_pattern=table.name,
                object_pattern=obj.name,
            )
        )
        assert np.abs(varied.rgb.astype(int) - first.rgb).mean() > 5.0
        np.testing.assert_array_equal(varied.depth_m, first.depth_m)
    np.testing.assert_array_equal(render(PLAIN).rgb, first.rgb)


def test_drawn_patterns_follow_the_probabilities():
    ranges = VariationRanges(table_texture_probability=0.5, object_texture_probability=0.0)
    draws = [
        draw_variation(np.random.default_rng(s), PLAIN.object_rgba, ranges) for s in range(400)
    ]
    textured = sum(d.table_pattern is not None for d in draws)
    assert 160 <= textured <= 240  # binomial(400, 0.5): ±4 sigma
    assert all(d.object_pattern is None for d in draws)
    assert {d.table_pattern for d in draws} == {p.name for p in TABLE_PATTERNS} | {None}
