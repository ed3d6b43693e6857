"""Grasp policies: one callable signature (:mod:`.base`), found by name in :mod:`.registry`.

Importing this package registers the built-in policies (``oracle``, ``pca``); any other
``--policy`` value is a detector checkpoint path (:mod:`.learned`).
"""

from simgrasp.policies import oracle, pca  # noqa: F401 - registers the policies
from simgrasp.policies.base import Policy, View
from simgrasp.policies.registry import make_policy, policy_names, register_policy

__all__ = ["Policy", "View", "make_policy", "policy_names", "register_policy"]
