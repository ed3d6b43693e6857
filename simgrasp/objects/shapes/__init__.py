"""Geometric building blocks for procedural objects: each returns a :class:`Solid`."""

from simgrasp.objects.shapes.convex2d import convex_partition
from simgrasp.objects.shapes.extrude import extrude
from simgrasp.objects.shapes.rest import rest_stably
from simgrasp.objects.shapes.revolve import revolve
from simgrasp.objects.shapes.solid import Solid, box_solid, convex_solid, to_object_frame, union
from simgrasp.objects.shapes.sweep import sweep

__all__ = [
    "Solid",
    "box_solid",
    "convex_partition",
    "convex_solid",
    "extrude",
    "rest_stably",
    "revolve",
    "sweep",
    "to_object_frame",
    "union",
]
