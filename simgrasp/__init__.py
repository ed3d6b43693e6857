"""simgrasp: a MuJoCo closed-loop grasp benchmark around the oriented-anchor-box detector.

The public API is this module's names (``simgrasp.Benchmark``, ``simgrasp.GraspPoses``...):
the benchmark and its results, protocols and trial configuration, the object library, the
policy interface, and what a policy returns. They are imported on first use, so
``import simgrasp`` stays light (no MuJoCo, torch or trimesh until a name needs them).

Importing the package sets ``MUJOCO_GL=egl`` unless the user chose a backend already:
EGL (Mesa) renders off-screen on a CPU-only machine, where GLFW and OSMesa do not.
"""

import importlib
import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])

__version__ = "0.1.0"

#: Each public name and the module it lives in.
_PUBLIC = {
    # the benchmark and its results
    "Benchmark": "simgrasp.bench.benchmark",
    "RunResult": "simgrasp.bench.benchmark",
    "RayBackend": "simgrasp.bench.ray_backend",
    "TrialRecord": "simgrasp.analysis.record",
    "read_trials": "simgrasp.analysis.report",
    "summarize": "simgrasp.analysis.report",
    "Failure": "simgrasp.grasp.outcome",
    # protocols and configuration
    "PROTOCOLS": "simgrasp.bench.protocol",
    "Protocol": "simgrasp.bench.protocol",
    "get_protocol": "simgrasp.bench.protocol",
    "TrialConfig": "simgrasp.bench.trial",
    "ClutterConfig": "simgrasp.sim.clutter",
    "PerturbationConfig": "simgrasp.sim.perturbation",
    # objects
    "ObjectAsset": "simgrasp.objects.asset",
    "load_library": "simgrasp.objects.library",
    "load_objects_dir": "simgrasp.objects.user_meshes",
    # policies: what they see and return
    "Policy": "simgrasp.policies.base",
    "View": "simgrasp.policies.base",
    "PrivilegedView": "simgrasp.policies.base",
    "NamedPolicy": "simgrasp.policies.base",
    "make_policy": "simgrasp.policies.registry",
    "register_policy": "simgrasp.policies.registry",
    "register_checkpoint_format": "simgrasp.policies.registry",
    "IsolatedPolicy": "simgrasp.policies.isolation",
    "PolicyLimits": "simgrasp.policies.isolation",
    "Detections": "simgrasp.grasp.rectangle",
    "GraspRectangle": "simgrasp.grasp.rectangle",
    "GraspPoses": "simgrasp.grasp.pose",
    "GraspPose": "simgrasp.grasp.pose",
    "CameraIntrinsics": "simgrasp.camera_model",
}

__all__ = ["__version__", *_PUBLIC]


def __getattr__(name: str) -> object:
    if name not in _PUBLIC:
        raise AttributeError(f"module 'simgrasp' has no attribute {name!r}")
    if _PUBLIC[name] == "simgrasp.policies.registry":
        importlib.import_module("simgrasp.policies")  # registers the built-in policies
    value = getattr(importlib.import_module(_PUBLIC[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
