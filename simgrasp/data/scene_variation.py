"""Per-image appearance variation of a compiled world: colours, lights, camera pose, sensor.

A :class:`SceneVariation` is drawn from :class:`VariationRanges` with the image's RNG and
applied to the MuJoCo model *after* compilation (``geom_rgba``, ``mat_rgba``,
``light_pos``/``light_diffuse``, ``vis.headlight``, ``cam_pos``/``cam_quat``). Values are
set relative to the model's values when :class:`ModelAppearance` first saw it, so applying
one variation after another never accumulates, and the physics is untouched.
"""

from __future__ import annotations

import colorsys
from dataclasses import dataclass

import mujoco
import numpy as np

#: The lights of ``scenes/table_workspace.xml`` that are varied.
LIGHTS = ("key", "fill")
TABLE_MATERIAL = "table_top"
OBJECT_VISUAL_GEOM = "object_visual"


@dataclass(frozen=True)
class VariationRanges:
    """What varies between images, and how much.

    Attributes:
        own_colour_probability: the object keeps its family colour (jittered) with this
            probability, else it gets a random colour.
        object_saturation, object_value: HSV ranges of a random object colour.
        table_saturation, table_value: HSV ranges of the table top's colour (any hue).
        key_light_shift_m: the key light moves up to this far in x and y [m].
        light_scale: the lights' diffuse intensity is scaled by a factor in this range.
        headlight_ambient: the headlight's ambient intensity.
        camera_shift_m: the head camera moves up to this far along each axis [m].
        camera_tilt_deg: the head camera turns up to this far about a random axis [deg].
        kinect_probability: the depth comes from the ``kinect`` model with this probability,
            else from ``ideal``.
    """

    own_colour_probability: float = 0.4
    object_saturation: tuple[float, float] = (0.15, 0.9)
    object_value: tuple[float, float] = (0.25, 0.95)
    table_saturation: tuple[float, float] = (0.0, 0.35)
    table_value: tuple[float, float] = (0.4, 0.85)
    key_light_shift_m: float = 0.5
    light_scale: tuple[float, float] = (0.6, 1.4)
    headlight_ambient: tuple[float, float] = (0.15, 0.35)
    camera_shift_m: float = 0.003
    camera_tilt_deg: float = 0.8
    kinect_probability: float = 0.7


@dataclass(frozen=True)
class SceneVariation:
    """The appearance of one image (colours as RGBA in [0, 1], offsets [m], angles [rad])."""

    object_rgba: tuple[float, float, float, float]
    table_rgba: tuple[float, float, float, float]
    key_light_shift_m: tuple[float, float]
    light_scale: tuple[float, float]
    headlight_ambient: float
    camera_shift_m: tuple[float, float, float]
    camera_rotation_vector_rad: tuple[float, float, float]
    depth_sensor: str

    def as_dict(self) -> dict:
        """JSON-ready form, numbers rounded to 6 decimals."""
        rounded = lambda v: [round(float(x), 6) for x in v]  # noqa: E731
        return {
            "object_rgba": rounded(self.object_rgba),
            "table_rgba": rounded(self.table_rgba),
            "key_light_shift_m": rounded(self.key_light_shift_m),
            "light_scale": rounded(self.light_scale),
            "headlight_ambient": round(self.headlight_ambient, 6),
            "camera_shift_m": rounded(self.camera_shift_m),
            "camera_rotation_vector_rad": rounded(self.camera_rotation_vector_rad),
            "depth_sensor": self.depth_sensor,
        }


def _hsv_rgba(h: float, s: float, v: float) -> tuple[float, float, float, float]:
    return (*(float(c) for c in colorsys.hsv_to_rgb(h, s, v)), 1.0)


def draw_variation(
    rng: np.random.Generator,
    base_object_rgba: tuple[float, float, float, float],
    ranges: VariationRanges = VariationRanges(),
) -> SceneVariation:
    """One image's appearance; ``base_object_rgba`` is the object family's colour."""
    if rng.random() < ranges.own_colour_probability:
        h, s, v = colorsys.rgb_to_hsv(*base_object_rgba[:3])
        object_rgba = _hsv_rgba(
            (h + rng.uniform(-0.04, 0.04)) % 1.0,
            float(np.clip(s * rng.uniform(0.8, 1.2), 0.0, 1.0)),
            float(np.clip(v * rng.uniform(0.8, 1.2), 0.05, 1.0)),
        )
    else:
        object_rgba = _hsv_rgba(
            rng.uniform(0.0, 1.0),
            rng.uniform(*ranges.object_saturation),
            rng.uniform(*ranges.object_value),
        )
    table_rgba = _hsv_rgba(
        rng.uniform(0.0, 1.0),
        rng.uniform(*ranges.table_saturation),
        rng.uniform(*ranges.table_value),
    )
    axis = rng.standard_normal(3)
    axis /= np.linalg.norm(axis)
    tilt_rad = np.deg2rad(rng.uniform(0.0, ranges.camera_tilt_deg))
    return SceneVariation(
        object_rgba=object_rgba,
        table_rgba=table_rgba,
        key_light_shift_m=tuple(float(x) for x in rng.uniform(-1, 1, 2) * ranges.key_light_shift_m),
        light_scale=tuple(float(x) for x in rng.uniform(*ranges.light_scale, 2)),
        headlight_ambient=float(rng.uniform(*ranges.headlight_ambient)),
        camera_shift_m=tuple(float(x) for x in rng.uniform(-1, 1, 3) * ranges.camera_shift_m),
        camera_rotation_vector_rad=tuple(float(x) for x in axis * tilt_rad),
        depth_sensor="kinect" if rng.random() < ranges.kinect_probability else "ideal",
    )


class ModelAppearance:
    """The varied fields of one model as compiled, and :meth:`apply` to set a variation."""

    def __init__(self, model: mujoco.MjModel, camera: str) -> None:
        self.model = model
        self._lights = [model.light(name).id for name in LIGHTS]
        self._camera = model.camera(camera).id
        self._material = model.material(TABLE_MATERIAL).id
        self._object_geom = model.geom(OBJECT_VISUAL_GEOM).id
        self._light_pos = model.light_pos[self._lights].copy()
        self._light_diffuse = model.light_diffuse[self._lights].copy()
        self._cam_pos = model.cam_pos[self._camera].copy()
        self._cam_quat = model.cam_quat[self._camera].copy()

    def apply(self, variation: SceneVariation) -> None:
        """Set the model's colours, lights and camera pose to ``variation`` (call
        ``mj_forward`` before rendering, so the camera's pose is recomputed)."""
        model = self.model
        model.geom_rgba[self._object_geom] = variation.object_rgba
        model.mat_rgba[self._material] = variation.table_rgba
        key, fill = self._lights
        model.light_pos[key] = self._light_pos[0] + [*variation.key_light_shift_m, 0.0]
        model.light_diffuse[key] = self._light_diffuse[0] * variation.light_scale[0]
        model.light_diffuse[fill] = self._light_diffuse[1] * variation.light_scale[1]
        model.vis.headlight.ambient[:] = variation.headlight_ambient
        model.cam_pos[self._camera] = self._cam_pos + np.asarray(variation.camera_shift_m)
        rotation_vector = np.asarray(variation.camera_rotation_vector_rad)
        angle_rad = float(np.linalg.norm(rotation_vector))
        turn = np.zeros(4)
        mujoco.mju_axisAngle2Quat(turn, rotation_vector / max(angle_rad, 1e-12), angle_rad)
        quat = np.zeros(4)
        mujoco.mju_mulQuat(quat, turn, self._cam_quat)  # turned about world-fixed axes
        model.cam_quat[self._camera] = quat
