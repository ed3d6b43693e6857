"""Procedural generators of the paper's 24 objects, registered in :data:`GENERATORS`.

Importing this package registers every family (fruits, tools, containers, others).
"""

from simgrasp.objects.generators import containers, fruits, others, tools
from simgrasp.objects.generators.registry import (
    BENCHMARK_SEED,
    CATEGORIES,
    GENERATORS,
    ObjectGenerator,
    get_generator,
    register,
    vary,
)

#: The family modules, in the paper's category order.
FAMILIES = (fruits, tools, containers, others)

__all__ = [
    "BENCHMARK_SEED",
    "CATEGORIES",
    "FAMILIES",
    "GENERATORS",
    "ObjectGenerator",
    "get_generator",
    "register",
    "vary",
]
