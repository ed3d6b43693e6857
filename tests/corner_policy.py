"""A policy that always grasps the image's top-left corner, on the table far from any object:
an outside policy (``tests.corner_policy:make_policy``) that loses every trial."""

import numpy as np

from simgrasp.grasp.rectangle import Detections


def make_policy(arg):
    def corner(view, rng):
        return Detections(np.array([[40.0, 40.0, 30.0, 15.0, 0.0]]), np.array([0.9]))

    return corner
