"""One registry type for every set of named things: policies, depth sensors, object
generators, training families, backbones, matchers.

The contract, for every registry:

- a name is registered once; registering it again raises ``ValueError`` (a programming
  error, caught by the tests at import time, never a silent overwrite);
- :meth:`Registry.lookup` of an unknown name raises :class:`~simgrasp.errors.UserError`
  naming the kind and listing the valid names, in registration order, so the CLI's error
  messages and choices come from the registry itself;
- a registry is a read-only ``Mapping`` from name to item in registration order
  (``name in registry``, ``registry[name]``, iteration, ``len``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from typing import Generic, TypeVar

from simgrasp.errors import UserError

T = TypeVar("T")


class Registry(Mapping[str, T], Generic[T]):
    """Named items of one kind (see the module docstring for the contract).

    Args:
        kind: what an item is, singular, for messages (``"depth sensor"``).
        plural: its plural (default ``kind + "s"``).
    """

    def __init__(self, kind: str, plural: str | None = None) -> None:
        self.kind = kind
        self.plural = plural or f"{kind}s"
        self._items: dict[str, T] = {}

    def register(self, name: str, item: T) -> T:
        """Add ``item`` under ``name`` and return it; ``ValueError`` if the name is taken."""
        if name in self._items:
            raise ValueError(f"{self.kind} {name!r} is registered twice")
        self._items[name] = item
        return item

    def add(self, name: str) -> Callable[[T], T]:
        """A decorator registering the decorated object under ``name``."""

        def decorator(item: T) -> T:
            return self.register(name, item)

        return decorator

    def lookup(self, name: str) -> T:
        """The item called ``name``; a :class:`UserError` lists the valid names otherwise."""
        try:
            return self._items[name]
        except KeyError:
            raise UserError(
                f"unknown {self.kind} {name!r}; valid {self.plural}: {', '.join(self._items)}"
            ) from None

    def __getitem__(self, name: str) -> T:
        return self._items[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)

    def __repr__(self) -> str:
        return f"Registry({self.kind!r}: {', '.join(self._items)})"
