"""What the simulator needs to know about one graspable object."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from simgrasp.objects.materials import get_material

#: The split an object belongs to: the paper's familiar/unseen, or a user's own meshes.
SPLITS = ("familiar", "unseen", "custom")


@dataclass(frozen=True)
class CollisionSource:
    """How a user mesh's collision parts were made (:mod:`.decomposition_chain`).

    Attributes:
        method: the step that made them: ``convex`` (the mesh is convex: its hull),
            ``coacd``, ``coacd_preprocessed``, ``vhacd`` or ``convex_hull`` (the last
            resort: concave regions filled in).
        parts: how many convex parts.
        seconds: how long that step took when the mesh was prepared (possibly by an earlier
            run, whose result was cached) [s].
    """

    method: str
    parts: int
    seconds: float

    def as_dict(self) -> dict[str, str | int | float]:
        """``{method, parts, seconds}``, as ``run.json`` and the rows record it."""
        return {"method": self.method, "parts": self.parts, "seconds": self.seconds}


@dataclass(frozen=True)
class ObjectAsset:
    """One object of the library, as stored on disk.

    Frames and units: meshes are in metres in the *object frame*, whose z axis is up when
    the object rests in its natural pose on a table (the pose it is spawned in, before a
    random yaw), with the origin at the centre of the mesh's bounding box footprint and
    the lowest vertex at z = 0.

    Attributes:
        name: unique name, e.g. ``"banana"``; a user mesh is named after its file stem.
        category: ``fruits``, ``tools``, ``containers``, ``others`` (the paper's sorts) or,
            for a user mesh, the name of its sub-folder.
        split: one of :data:`SPLITS`.
        mass_kg: total mass [kg].
        material: its surface material (:mod:`simgrasp.objects.materials`), which sets
            the range its friction coefficient is drawn from in each trial.
        visual_mesh: the watertight render mesh (OBJ).
        collision_meshes: convex parts (OBJ) whose union follows the shape; a cup, bowl,
            tray, scissors or pliers has several.
        size_m: axis-aligned bounding box extents ``(x, y, z)`` in the object frame [m].
        rgba: base colour, each channel in ``[0, 1]``.
        transparent: True if a depth sensor sees through it (the glass).
        collision: how the collision parts of a user's mesh were made; None for the
            library's objects (their generators build their parts).
    """

    name: str
    category: str
    split: str
    mass_kg: float
    material: str
    visual_mesh: Path
    collision_meshes: tuple[Path, ...]
    size_m: tuple[float, float, float]
    rgba: tuple[float, float, float, float]
    transparent: bool = False
    collision: CollisionSource | None = None

    @property
    def friction_range(self) -> tuple[float, float]:
        """``(low, high)`` sliding friction of a gripper pad on this object's material."""
        return get_material(self.material).friction_range

    @property
    def nominal_friction(self) -> float:
        """The middle of :attr:`friction_range`: the coefficient a world starts with."""
        return get_material(self.material).nominal_friction
