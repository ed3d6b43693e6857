"""The policy registry: the CLI's ``--policy`` choices and error messages come from here.

Named policies register a factory with :func:`register_policy`. Any other ``--policy`` value
is taken as the path of a detector checkpoint.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from simgrasp.errors import UserError
from simgrasp.policies.base import Policy

#: The detector checkpoint simgrasp ships and runs when no ``--policy`` is given.
DEFAULT_CHECKPOINT = Path(__file__).resolve().parents[2] / "policies" / "default.pt"

PolicyFactory = Callable[[], Policy]
_FACTORIES: dict[str, PolicyFactory] = {}


def register_policy(name: str) -> Callable[[PolicyFactory], PolicyFactory]:
    """Decorator registering a zero-argument factory under ``name``."""

    def decorator(factory: PolicyFactory) -> PolicyFactory:
        if name in _FACTORIES:
            raise ValueError(f"policy {name!r} registered twice")
        _FACTORIES[name] = factory
        return factory

    return decorator


def policy_names() -> tuple[str, ...]:
    """The names of the registered (non-checkpoint) policies."""
    return tuple(sorted(_FACTORIES))


def make_policy(spec: str) -> Policy:
    """The policy named ``spec``, or the learned detector stored at path ``spec``."""
    if spec in _FACTORIES:
        return _FACTORIES[spec]()
    path = Path(spec).expanduser()
    if path.suffix in {".pt", ".pth", ".ckpt"} or path.exists():
        if not path.is_file():
            raise UserError(f"checkpoint {str(path)!r} does not exist")
        from simgrasp.policies.learned import LearnedPolicy

        return LearnedPolicy.from_checkpoint(path)
    raise UserError(
        f"unknown policy {spec!r}; valid: {', '.join(policy_names())}, or a checkpoint path (.pt)"
    )
