"""Perturbations of the scene a trial is seen in: the head camera bumped after calibration,
other lighting, and the object in another of its stable poses, each drawn per trial.

:class:`LightsAndCamera` sets the lights of ``scenes/table_workspace.xml`` and one camera
relative to their compiled values (so one setting after another never accumulates, and the
physics is untouched); the dataset's appearance variation uses it too. A
:class:`PerturbationConfig` says how far each knob goes; the named knobs of
:data:`PERTURBATION_KNOBS` (``simgrasp run --perturb camera,lighting``) combine into one.
A camera moved after calibration is what makes this a perturbation: the trial still maps
grasps with the calibration of the unmoved camera, as a robot whose camera was knocked would.
The ``pose`` knob rests the object in a stable pose other than its natural one
(:mod:`simgrasp.objects.resting_poses`: a flipped pair of scissors, a cup on its side),
drawn with the poses' drop probabilities; the trial applies it when it spawns the object.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields, replace

import mujoco
import numpy as np

from simgrasp.registry import Registry

#: The lights of ``scenes/table_workspace.xml`` that vary: the key light and the fill light.
LIGHTS = ("key", "fill")


class LightsAndCamera:
    """The compiled pose of one camera and the intensity and place of :data:`LIGHTS`, and
    :meth:`set` to move them relative to those values."""

    def __init__(self, model: mujoco.MjModel, camera: str) -> None:
        self.model = model
        self._lights = [model.light(name).id for name in LIGHTS]
        self._camera = model.camera(camera).id
        self._light_pos = model.light_pos[self._lights].copy()
        self._light_diffuse = model.light_diffuse[self._lights].copy()
        self._cam_pos = model.cam_pos[self._camera].copy()
        self._cam_quat = model.cam_quat[self._camera].copy()

    def set(
        self,
        camera_shift_m: Sequence[float] = (0.0, 0.0, 0.0),
        camera_rotation_vector_rad: Sequence[float] = (0.0, 0.0, 0.0),
        key_light_shift_m: Sequence[float] = (0.0, 0.0),
        light_scale: Sequence[float] = (1.0, 1.0),
    ) -> None:
        """Move the camera by ``camera_shift_m`` (3,) [m] and turn it by the rotation vector
        ``camera_rotation_vector_rad`` (3,) about world-fixed axes; move the key light by
        ``key_light_shift_m`` (x, y) [m] and scale the (key, fill) diffuse intensities by
        ``light_scale``. Call ``mj_forward`` before rendering."""
        model = self.model
        key, fill = self._lights
        model.light_pos[key] = self._light_pos[0] + [*key_light_shift_m, 0.0]
        model.light_diffuse[key] = self._light_diffuse[0] * light_scale[0]
        model.light_diffuse[fill] = self._light_diffuse[1] * light_scale[1]
        model.cam_pos[self._camera] = self._cam_pos + np.asarray(camera_shift_m)
        rotation_vector = np.asarray(camera_rotation_vector_rad, dtype=np.float64)
        angle_rad = float(np.linalg.norm(rotation_vector))
        turn = np.zeros(4)
        mujoco.mju_axisAngle2Quat(turn, rotation_vector / max(angle_rad, 1e-12), angle_rad)
        quat = np.zeros(4)
        mujoco.mju_mulQuat(quat, turn, self._cam_quat)
        model.cam_quat[self._camera] = quat


@dataclass(frozen=True)
class Perturbation:
    """One trial's drawn perturbation (the arguments of :meth:`LightsAndCamera.set`)."""

    camera_shift_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    camera_rotation_vector_rad: tuple[float, float, float] = (0.0, 0.0, 0.0)
    key_light_shift_m: tuple[float, float] = (0.0, 0.0)
    light_scale: tuple[float, float] = (1.0, 1.0)
    #: ``(q,)`` with q in [0, 1): which other stable pose (by its drop probability); ``()``
    #: for the natural pose.
    resting_pose_quantile: tuple[float, ...] = ()

    def apply(self, target: LightsAndCamera) -> None:
        target.set(
            self.camera_shift_m,
            self.camera_rotation_vector_rad,
            self.key_light_shift_m,
            self.light_scale,
        )

    def as_dict(self) -> dict[str, list[float]]:
        """Each drawn value, rounded (a knob that was not drawn is left out)."""
        values = {f.name: [round(float(v), 6) for v in getattr(self, f.name)] for f in fields(self)}
        return {name: v for name, v in values.items() if v}


@dataclass(frozen=True)
class PerturbationConfig:
    """How far each perturbation goes; all zero (the default) is no perturbation.

    Attributes:
        camera_shift_m: the head camera moves up to this far along each axis [m].
        camera_tilt_deg: it turns up to this far about a random axis [deg].
        light_scale: each light's diffuse intensity is scaled by a factor in this range.
        key_light_shift_m: the key light moves up to this far in x and y [m].
        other_resting_pose: the object rests in a stable pose other than its natural one.
    """

    camera_shift_m: float = 0.0
    camera_tilt_deg: float = 0.0
    light_scale: tuple[float, float] = (1.0, 1.0)
    key_light_shift_m: float = 0.0
    other_resting_pose: bool = False

    @property
    def active(self) -> bool:
        return self != PerturbationConfig()

    def describe(self) -> str:
        """What this perturbs, in words with its ranges (for help texts)."""
        parts = []
        if self.camera_shift_m or self.camera_tilt_deg:
            parts.append(
                f"the head camera moved up to {1000 * self.camera_shift_m:g} mm and turned up "
                f"to {self.camera_tilt_deg:g} degree after calibration"
            )
        if self.light_scale != (1.0, 1.0):
            low, high = self.light_scale
            parts.append(f"light intensities x{low:g}-{high:g}")
        if self.key_light_shift_m:
            parts.append(f"the key light moved up to {self.key_light_shift_m:g} m")
        if self.other_resting_pose:
            parts.append("the object resting in another of its stable poses")
        return ", ".join(parts) or "nothing"

    def draw(self, rng: np.random.Generator) -> Perturbation:
        """One trial's perturbation, drawn with ``rng``."""
        axis = rng.standard_normal(3)
        turn = axis / np.linalg.norm(axis) * np.deg2rad(rng.uniform(0.0, self.camera_tilt_deg))
        shift = rng.uniform(-1.0, 1.0, 3) * self.camera_shift_m
        key = rng.uniform(-1.0, 1.0, 2) * self.key_light_shift_m
        scale = rng.uniform(*self.light_scale, 2)
        quantile = (float(rng.uniform()),) if self.other_resting_pose else ()
        return Perturbation(
            camera_shift_m=(float(shift[0]), float(shift[1]), float(shift[2])),
            camera_rotation_vector_rad=(float(turn[0]), float(turn[1]), float(turn[2])),
            key_light_shift_m=(float(key[0]), float(key[1])),
            light_scale=(float(scale[0]), float(scale[1])),
            resting_pose_quantile=quantile,
        )


#: The named knobs of ``--perturb``.
PERTURBATION_KNOBS: Registry[PerturbationConfig] = Registry("perturbation")
PERTURBATION_KNOBS.register("camera", PerturbationConfig(camera_shift_m=0.005, camera_tilt_deg=1.0))
PERTURBATION_KNOBS.register(
    "lighting", PerturbationConfig(light_scale=(0.4, 1.6), key_light_shift_m=0.5)
)
PERTURBATION_KNOBS.register("pose", PerturbationConfig(other_resting_pose=True))


def combined_perturbations(names: Sequence[str]) -> PerturbationConfig:
    """The knobs ``names`` together (each a :data:`PERTURBATION_KNOBS` name; a UserError
    lists the valid ones otherwise)."""
    none = combined = PerturbationConfig()
    for name in names:
        knob = PERTURBATION_KNOBS.lookup(name)
        changes = {
            f.name: getattr(knob, f.name)
            for f in fields(knob)
            if getattr(knob, f.name) != getattr(none, f.name)
        }
        combined = replace(combined, **changes)
    return combined
