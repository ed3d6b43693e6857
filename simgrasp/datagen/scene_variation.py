"""Per-image appearance variation of a compiled world: colours, textures, lights, camera
pose, sensor.

A :class:`SceneVariation` is drawn from :class:`VariationRanges` with the image's RNG and
applied to the MuJoCo model *after* compilation (``geom_rgba``, ``geom_matid``,
``mat_rgba``, ``light_pos``/``light_diffuse``, ``vis.headlight``, ``cam_pos``/``cam_quat``).
Values are set relative to the model's values when :class:`ModelAppearance` first saw it,
so applying one variation after another never accumulates, and the physics is untouched.

Textures: :func:`add_texture_bank` adds, before compilation, one material per pattern of
:data:`TABLE_PATTERNS` (2D, tiled over the table top) and :data:`OBJECT_PATTERNS` (cube
maps, which MuJoCo projects onto a mesh without texture coordinates). The patterns are
grey levels; an image picks one (or none) per surface and tints it with its drawn colour.
"""

from __future__ import annotations

import colorsys
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from simgrasp.sim.perturbation import LightsAndCamera
from simgrasp.sim.world import object_body_name

TABLE_MATERIAL = "table_top"
TABLE_GEOM = "table_top"


@dataclass(frozen=True)
class TexturePattern:
    """A MuJoCo builtin texture in grey levels (tinted per image by the material colour).

    Attributes:
        name: the material and texture name.
        builtin: ``"checker"``, ``"gradient"`` or ``"speckle"`` (flat with random marks).
        contrast: the second grey level is ``1 - contrast`` (the first is white).
        texels: texture width and height [texels].
        repeat: tiles across the surface (2D textures only).
        speckle_fraction: share of texels marked dark (``"speckle"`` only).
    """

    name: str
    builtin: str
    contrast: float
    texels: int = 64
    repeat: float = 1.0
    speckle_fraction: float = 0.0


#: Table-top patterns (the top is 0.72 m x 1.15 m; ``repeat`` tiles span it).
TABLE_PATTERNS = (
    TexturePattern("table_checker_coarse", "checker", 0.25, texels=64, repeat=6.0),
    TexturePattern("table_checker_fine", "checker", 0.15, texels=64, repeat=24.0),
    TexturePattern("table_gradient", "gradient", 0.45, texels=128, repeat=1.0),
    TexturePattern("table_speckle_sparse", "speckle", 0.6, 256, 3.0, speckle_fraction=0.03),
    TexturePattern("table_speckle_dense", "speckle", 0.3, 256, 3.0, speckle_fraction=0.3),
)
#: Object patterns, cube-mapped over the object's bounding box.
OBJECT_PATTERNS = (
    TexturePattern("object_checker", "checker", 0.35, texels=32),
    TexturePattern("object_gradient", "gradient", 0.5, texels=64),
    TexturePattern("object_speckle", "speckle", 0.5, 64, speckle_fraction=0.15),
)

_BUILTINS = {
    "checker": mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
    "gradient": mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
    "speckle": mujoco.mjtBuiltin.mjBUILTIN_FLAT,
}


def _add_pattern(spec: mujoco.MjSpec, pattern: TexturePattern, texture_type) -> None:
    dark = [1.0 - pattern.contrast] * 3
    speckled = pattern.speckle_fraction > 0.0
    spec.add_texture(
        name=pattern.name,
        type=texture_type,
        builtin=_BUILTINS[pattern.builtin],
        width=pattern.texels,
        height=pattern.texels,
        rgb1=[1.0, 1.0, 1.0],
        rgb2=dark,
        mark=mujoco.mjtMark.mjMARK_RANDOM if speckled else mujoco.mjtMark.mjMARK_NONE,
        random=pattern.speckle_fraction,
        markrgb=dark,
    )
    textures = [""] * int(mujoco.mjtTextureRole.mjNTEXROLE)
    textures[int(mujoco.mjtTextureRole.mjTEXROLE_RGB)] = pattern.name
    spec.add_material(
        name=pattern.name,
        textures=textures,
        texrepeat=[pattern.repeat, pattern.repeat],
        specular=0.1,
    )


def add_texture_bank(spec: mujoco.MjSpec) -> None:
    """Add the materials of :data:`TABLE_PATTERNS` and :data:`OBJECT_PATTERNS` to ``spec``
    (before compiling); nothing uses them until :meth:`ModelAppearance.apply` does."""
    for pattern in TABLE_PATTERNS:
        _add_pattern(spec, pattern, mujoco.mjtTexture.mjTEXTURE_2D)
    for pattern in OBJECT_PATTERNS:
        _add_pattern(spec, pattern, mujoco.mjtTexture.mjTEXTURE_CUBE)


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
        table_texture_probability: the table top gets one of :data:`TABLE_PATTERNS`
            (uniformly) with this probability, else it is plain.
        object_texture_probability: the same for the object and :data:`OBJECT_PATTERNS`.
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
    table_texture_probability: float = 0.5
    object_texture_probability: float = 0.35


@dataclass(frozen=True)
class SceneVariation:
    """The appearance of one image (colours as RGBA in [0, 1], offsets [m], angles [rad];
    the texture patterns by name, None for a plain surface)."""

    object_rgba: tuple[float, float, float, float]
    table_rgba: tuple[float, float, float, float]
    key_light_shift_m: tuple[float, float]
    light_scale: tuple[float, float]
    headlight_ambient: float
    camera_shift_m: tuple[float, float, float]
    camera_rotation_vector_rad: tuple[float, float, float]
    depth_sensor: str
    table_pattern: str | None = None
    object_pattern: str | None = None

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
            "table_pattern": self.table_pattern,
            "object_pattern": self.object_pattern,
        }


def _hsv_rgba(h: float, s: float, v: float) -> tuple[float, float, float, float]:
    r, g, b = colorsys.hsv_to_rgb(h, s, v)
    return (float(r), float(g), float(b), 1.0)


def _pair(values: np.ndarray) -> tuple[float, float]:
    """A ``(2,)`` array as a tuple of two floats."""
    x, y = values
    return (float(x), float(y))


def _triple(values: np.ndarray) -> tuple[float, float, float]:
    """A ``(3,)`` array as a tuple of three floats."""
    x, y, z = values
    return (float(x), float(y), float(z))


def _draw_pattern(
    rng: np.random.Generator, patterns: tuple[TexturePattern, ...], probability: float
) -> str | None:
    if rng.random() >= probability:
        return None
    return patterns[int(rng.integers(len(patterns)))].name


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
        key_light_shift_m=_pair(rng.uniform(-1, 1, 2) * ranges.key_light_shift_m),
        light_scale=_pair(rng.uniform(*ranges.light_scale, 2)),
        headlight_ambient=float(rng.uniform(*ranges.headlight_ambient)),
        camera_shift_m=_triple(rng.uniform(-1, 1, 3) * ranges.camera_shift_m),
        camera_rotation_vector_rad=_triple(axis * tilt_rad),
        depth_sensor="kinect" if rng.random() < ranges.kinect_probability else "ideal",
        table_pattern=_draw_pattern(rng, TABLE_PATTERNS, ranges.table_texture_probability),
        object_pattern=_draw_pattern(rng, OBJECT_PATTERNS, ranges.object_texture_probability),
    )


class ModelAppearance:
    """The varied fields of one model as compiled, and :meth:`apply` to set a variation."""

    def __init__(self, model: mujoco.MjModel, camera: str, n_objects: int = 1) -> None:
        """``model`` must hold the :func:`add_texture_bank` materials and ``n_objects``
        objects (a clutter scene's several)."""
        self.model = model
        self._lights_and_camera = LightsAndCamera(model, camera)
        self._material = model.material(TABLE_MATERIAL).id
        self._table_geom = model.geom(TABLE_GEOM).id
        self._object_geoms = [
            model.geom(f"{object_body_name(i)}_visual").id for i in range(n_objects)
        ]
        self._object_materials = [int(model.geom_matid[g]) for g in self._object_geoms]
        self._patterns = {
            p.name: model.material(p.name).id for p in TABLE_PATTERNS + OBJECT_PATTERNS
        }

    def apply(self, variation: SceneVariation, neighbours: Sequence[SceneVariation] = ()) -> None:
        """Set the model's colours, lights and camera pose to ``variation`` (call
        ``mj_forward`` before rendering, so the camera's pose is recomputed); in a scene of
        several objects, object ``i >= 1`` takes the colour and pattern of
        ``neighbours[i - 1]``."""
        model = self.model
        looks = (variation, *neighbours)
        for geom, material, look in zip(
            self._object_geoms, self._object_materials, looks, strict=True
        ):
            model.geom_rgba[geom] = look.object_rgba
            model.geom_matid[geom] = (
                self._patterns[look.object_pattern] if look.object_pattern is not None else material
            )
        table_material = (
            self._patterns[variation.table_pattern]
            if variation.table_pattern is not None
            else self._material
        )
        model.geom_matid[self._table_geom] = table_material
        model.mat_rgba[table_material] = variation.table_rgba
        model.vis.headlight.ambient[:] = variation.headlight_ambient
        self._lights_and_camera.set(
            variation.camera_shift_m,
            variation.camera_rotation_vector_rad,
            variation.key_light_shift_m,
            variation.light_scale,
        )
