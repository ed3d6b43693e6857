"""One object (or a clutter scene's several) on the table in front of the arm, seen by the
head camera: the scene a benchmark trial and a dataset image are both taken in.

:class:`ArmScene` is the common core of the benchmark's per-object session
(:class:`simgrasp.bench.trial.ObjectSession`) and the dataset's per-object scene
(:class:`simgrasp.datagen.sim_dataset.ObjectScene`): the compiled world with the arm's rest
poses and the head camera's renderer, built once and reused for all of the object's trials
or images.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import mujoco

from simgrasp.control.ik import build_arm_world
from simgrasp.objects.asset import ObjectAsset
from simgrasp.sim.camera import RGBDCamera
from simgrasp.sim.robot import HEAD_CAMERA
from simgrasp.sim.world import WorldConfig


class ArmScene:
    """The world of one object (or several) and its head-camera renderer.

    Attributes:
        assets: the objects, in the world's order.
        asset: the first of them (the only one outside a clutter scene).
        world: the compiled :class:`~simgrasp.sim.world.World` (arm, table, objects).
        camera: the head camera's RGB-D renderer, ``image_size_px`` square.
    """

    def __init__(
        self,
        asset: ObjectAsset | Sequence[ObjectAsset],
        config: WorldConfig,
        before_compile: Callable[[mujoco.MjSpec], None] | None = None,
    ) -> None:
        self.assets = (asset,) if isinstance(asset, ObjectAsset) else tuple(asset)
        self.asset = self.assets[0]
        self.world = build_arm_world(self.assets, config, before_compile)
        size = config.image_size_px
        self.camera = RGBDCamera(self.world.model, HEAD_CAMERA, size, size)

    def close(self) -> None:
        """Free the renderer."""
        self.camera.close()
