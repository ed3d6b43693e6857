"""The graspable objects: the paper's 24-object library and users' own meshes."""

from simgrasp.objects.asset import SPLITS, ObjectAsset
from simgrasp.objects.decompose import convex_decomposition
from simgrasp.objects.library import ObjectLibrary, load_library
from simgrasp.objects.user_meshes import load_objects_dir

__all__ = [
    "SPLITS",
    "ObjectAsset",
    "ObjectLibrary",
    "convex_decomposition",
    "load_library",
    "load_objects_dir",
]
