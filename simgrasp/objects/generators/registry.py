"""The registry of procedural object generators, from which the benchmark library derives.

A generator is any function ``make(rng, params) -> Solid`` that draws one instance of an
object family from a frozen params dataclass (nominal sizes) and a numpy Generator (the
instance's random variation). The benchmark instance of each object is
``make(np.random.default_rng(BENCHMARK_SEED), default_params)``; training instances use other
seeds and params and never touch the benchmark ones.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from simgrasp.objects.shapes import Solid, rest_stably, to_object_frame
from simgrasp.registry import Registry

#: The paper's four object categories, in its table's order.
CATEGORIES = ("fruits", "tools", "containers", "others")

#: The seed of every benchmark instance (with the generator's default params).
BENCHMARK_SEED = 0


@dataclass(frozen=True)
class ObjectGenerator:
    """One object of the paper, and the family of shapes it is an instance of.

    Attributes:
        name: the benchmark object's name, e.g. ``"banana"``.
        category: one of :data:`CATEGORIES`.
        split: ``"familiar"`` or ``"unseen"`` (the paper's two sets).
        make: ``make(rng, params) -> Solid``, z up in the natural resting pose, any origin.
        default_params: the params of the benchmark instance (a frozen dataclass).
        density_kg_m3: effective density; mass = density x visual volume [kg/m^3].
        material: the surface material (:mod:`simgrasp.objects.materials`).
        rgba: base colour, channels in [0, 1].
        transparent: True if a depth sensor sees through it.
    """

    name: str
    category: str
    split: str
    make: Callable[[np.random.Generator, Any], Solid]
    default_params: Any
    density_kg_m3: float
    material: str
    rgba: tuple[float, float, float, float]
    transparent: bool = False

    def generate(self, rng: np.random.Generator, params: Any = None) -> Solid:
        """One instance at rest on a table (see :func:`rest_stably`), in the object frame of
        ``ObjectAsset``; ``params`` default to the benchmark's."""
        solid = self.make(rng, self.default_params if params is None else params)
        return to_object_frame(rest_stably(solid))

    def benchmark_instance(self) -> Solid:
        """The instance the benchmark uses: :data:`BENCHMARK_SEED` and the default params."""
        return self.generate(np.random.default_rng(BENCHMARK_SEED))

    def mass_kg(self, solid: Solid) -> float:
        """The mass of ``solid`` at this family's density [kg]."""
        return float(self.density_kg_m3 * solid.visual.volume)


GENERATORS: Registry[ObjectGenerator] = Registry("object generator")


def register(generator: ObjectGenerator) -> ObjectGenerator:
    """Add ``generator`` to :data:`GENERATORS`; names must be unique."""
    if generator.category not in CATEGORIES:
        raise ValueError(f"category {generator.category!r} is not one of {CATEGORIES}")
    if generator.split not in ("familiar", "unseen"):
        raise ValueError(f"split {generator.split!r} is not 'familiar' or 'unseen'")
    return GENERATORS.register(generator.name, generator)


def get_generator(name: str) -> ObjectGenerator:
    """The generator registered as ``name``; a UserError lists the valid names otherwise."""
    return GENERATORS.lookup(name)


def vary(rng: np.random.Generator, value: float, spread: float) -> float:
    """``value`` scaled by a factor drawn uniformly from ``[1 - spread, 1 + spread]``."""
    return float(value * (1.0 + rng.uniform(-spread, spread)))
