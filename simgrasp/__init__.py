"""simgrasp: a MuJoCo closed-loop grasp benchmark around the oriented-anchor-box detector.

Importing the package sets ``MUJOCO_GL=egl`` unless the user chose a backend already:
EGL (Mesa) renders off-screen on a CPU-only machine, where GLFW and OSMesa do not.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])

__version__ = "0.1.0"
