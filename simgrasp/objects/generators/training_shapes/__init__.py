"""Generic shape families of the training library that no benchmark generator draws:
hinged two-handled tools, thin-walled open containers and flat tools.

Each family is a ``draw_*(rng) -> params`` (a frozen dataclass holding every random
choice) and a ``make_*(rng, params) -> Solid`` in the family's design frame (z up, resting
on z = 0); :mod:`simgrasp.datagen.training_objects` turns them into training families.
They are built from the primitives of :mod:`simgrasp.objects.shapes` only.
"""

from simgrasp.objects.generators.training_shapes.flat_tool import (
    FLAT_STYLES,
    FlatToolParams,
    draw_flat_tool,
    make_flat_tool,
)
from simgrasp.objects.generators.training_shapes.hinged_tool import (
    HINGED_STYLES,
    HingedToolParams,
    draw_hinged_tool,
    make_hinged_tool,
)
from simgrasp.objects.generators.training_shapes.rim_container import (
    RimContainerParams,
    RoundContainerParams,
    TrayContainerParams,
    draw_rim_container,
    make_rim_container,
)

__all__ = [
    "FLAT_STYLES",
    "HINGED_STYLES",
    "FlatToolParams",
    "HingedToolParams",
    "RimContainerParams",
    "RoundContainerParams",
    "TrayContainerParams",
    "draw_flat_tool",
    "draw_hinged_tool",
    "draw_rim_container",
    "make_flat_tool",
    "make_hinged_tool",
    "make_rim_container",
]
