"""Surface materials and the friction a rubber gripper pad finds on each.

MuJoCo combines the friction of two touching geoms by taking the larger coefficient, so with
the pads' own mu = 1.5 every pad contact would grip at 1.5 whatever the object. Instead the
object's collision geoms get a higher contact ``priority`` than everything else
(:data:`OBJECT_CONTACT_PRIORITY`): MuJoCo then uses the object's ``condim``, friction and
solver parameters for every contact with it, and the object's coefficient is its
material's, *pad on material* (and the same coefficient against the table).

The ranges are sliding-friction coefficients of a soft rubber gripper pad on a dry surface of
the material, rounded from handbook values for rubber on smooth glass, glazed ceramic,
steel, hard plastics, wood and rubber (about 0.4-1.0, higher on rubber) and widened at the
low end for dust, wax or oil films; they are assumptions stated here, not measurements of
any one gripper. Each trial draws its object's coefficient uniformly within the range (the
row records it), so a policy is not scored on one lucky value.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simgrasp.registry import Registry

#: Contact priority of object collision geoms: higher than the pads', table's and arm's (0).
OBJECT_CONTACT_PRIORITY = 1
#: Torsional and rolling friction of object contacts (MuJoCo units: m), condim 4.
TORSIONAL_FRICTION_M = 0.005
ROLLING_FRICTION_M = 0.0001
#: Solver parameters of object contacts: the pads' stiff contact (the ``pad`` class of
#: ``scenes/baxter_left_arm.xml``), which the object's priority would otherwise replace
#: with MuJoCo's soft default. ``solref`` = (time constant [s], damping ratio).
CONTACT_SOLREF = (0.005, 1.0)
CONTACT_SOLIMP = (0.95, 0.99, 0.001, 0.5, 2.0)


@dataclass(frozen=True)
class Material:
    """A surface material.

    Attributes:
        name: e.g. ``"plastic"``.
        friction_range: ``(low, high)`` sliding friction coefficient of a rubber pad on it.
    """

    name: str
    friction_range: tuple[float, float]

    @property
    def nominal_friction(self) -> float:
        """The middle of the range: the coefficient where no trial draws one."""
        low, high = self.friction_range
        return 0.5 * (low + high)

    def draw_friction(self, rng: np.random.Generator) -> float:
        """A coefficient drawn uniformly within the range."""
        return float(rng.uniform(*self.friction_range))


MATERIALS: Registry[Material] = Registry("material")
for _material in (
    Material("glass", (0.35, 0.60)),
    Material("ceramic", (0.40, 0.60)),
    Material("metal", (0.40, 0.70)),
    Material("plastic", (0.45, 0.75)),
    Material("fruit", (0.50, 0.80)),
    Material("cardboard", (0.55, 0.80)),
    Material("wood", (0.60, 0.85)),
    Material("rubber", (0.90, 1.20)),
):
    MATERIALS.register(_material.name, _material)

#: The material of a user's mesh when nothing says otherwise.
DEFAULT_MATERIAL = "plastic"


def get_material(name: str) -> Material:
    """The material called ``name``; a UserError lists the valid names otherwise."""
    return MATERIALS.lookup(name)
