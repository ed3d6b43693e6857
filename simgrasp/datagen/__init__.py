"""Simulated dataset generation: training objects that are never benchmark objects
(:mod:`.training_objects`), per-image scene variation (:mod:`.scene_variation`), labels
verified by the free-floating gripper of :mod:`simgrasp.control.free_gripper`
(:mod:`.label_verification`), and the ``simgrasp dataset`` command's engine
(:mod:`.sim_dataset`), which writes the Cornell layout of :mod:`simgrasp.data`."""

from simgrasp.datagen.sim_dataset import DatasetConfig, SplitConfig, generate_dataset
from simgrasp.datagen.training_library import build_training_library
from simgrasp.objects.generators.training_families import TRAINING_FAMILIES

__all__ = [
    "TRAINING_FAMILIES",
    "DatasetConfig",
    "SplitConfig",
    "build_training_library",
    "generate_dataset",
]
