"""The policy registry: the CLI's ``--policy`` choices and error messages come from here.

Named policies register a factory with :func:`register_policy`. Any other ``--policy`` value
is taken as the path of a detector checkpoint.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from simgrasp.errors import UserError
from simgrasp.policies.base import Policy
from simgrasp.registry import Registry
from simgrasp.resources import shipped_dir

#: The detector checkpoint simgrasp ships and runs when no ``--policy`` is given.
DEFAULT_CHECKPOINT = shipped_dir("policies") / "default.pt"

PolicyFactory = Callable[[], Policy]
_FACTORIES: Registry[PolicyFactory] = Registry("policy", "policies")


def register_policy(name: str) -> Callable[[PolicyFactory], PolicyFactory]:
    """Decorator registering a zero-argument factory under ``name``."""
    return _FACTORIES.add(name)


def policy_names() -> tuple[str, ...]:
    """The names of the registered (non-checkpoint) policies."""
    return tuple(sorted(_FACTORIES))


def policy_label(spec: str) -> str:
    """A short name for a policy spec: the registered name, or a checkpoint's file stem."""
    return spec if spec in _FACTORIES else Path(spec).stem


def policy_source(spec: str) -> Path | None:
    """The checkpoint file a policy spec names (None for a registered policy)."""
    return None if spec in _FACTORIES else Path(spec).expanduser()


def make_policy(spec: str) -> Policy:
    """The policy named ``spec``, or the learned detector stored at path ``spec``."""
    if spec in _FACTORIES:
        return _FACTORIES[spec]()
    valid = f"valid: {', '.join(policy_names())}, or a checkpoint path (.pt)"
    if not spec.strip():
        raise UserError(f"--policy is empty; {valid}")
    path = Path(spec).expanduser()
    if path.is_dir():
        found = sorted(p.name for p in path.glob("*.pt"))[:3]
        inside = f" (it holds {', '.join(found)})" if found else ""
        raise UserError(f"--policy {str(path)!r} is a folder{inside}; give a checkpoint file")
    if path.suffix in {".pt", ".pth", ".ckpt"} or path.exists():
        if not path.is_file():
            raise UserError(f"checkpoint {str(path)!r} does not exist; {valid}")
        from simgrasp.policies.learned import LearnedPolicy

        return LearnedPolicy.from_checkpoint(path)
    raise UserError(f"unknown policy {spec!r}; {valid}")
