"""Grasp policies: one calling convention (:mod:`.base`), found by spec in :mod:`.registry`;
an outside policy runs in a child process (:mod:`.isolation`, replies by :mod:`.wire`).

Importing this package registers the built-in policies (``oracle``, ``pca``) and the
oriented-anchor detector's checkpoint model type (:mod:`.learned`).
"""

from simgrasp.policies import learned, oracle, pca  # noqa: F401 - registers them
from simgrasp.policies.base import NamedPolicy, Policy, PrivilegedView, View, is_privileged
from simgrasp.policies.isolation import IsolatedPolicy, PolicyFault, PolicyLimits
from simgrasp.policies.registry import (
    make_policy,
    parse_policy_spec,
    policy_names,
    register_checkpoint_format,
    register_policy,
)

__all__ = [
    "IsolatedPolicy",
    "NamedPolicy",
    "Policy",
    "PolicyFault",
    "PolicyLimits",
    "PrivilegedView",
    "View",
    "is_privileged",
    "make_policy",
    "parse_policy_spec",
    "policy_names",
    "register_checkpoint_format",
    "register_policy",
]
