"""Rectangle footprints: corners, overlap (separating axes) and clearance.

Independent of highway-env's collision code so that the simulator loop can check the
simulator against it; the geometry is the crate's ``sim::contact``
(``deltalane._core.footprint_contact``). A :class:`Rect` is the footprint of a
vehicle of length ``length`` [m] (along its heading) and width ``width`` [m]
centred at ``(x, y)`` [m] with heading ``heading`` [rad] — the same rectangle
as highway-env's ``RoadObject.polygon()``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from deltalane._core import footprint_contact

__all__ = ["Rect", "overlap", "clearance", "overlap_and_clearance"]


class Rect(NamedTuple):
    """A rotated rectangle: centre [m], heading [rad], length and width [m]."""

    x: float
    y: float
    heading: float
    length: float
    width: float

    def corners(self) -> list[tuple[float, float]]:
        """The four corners [m], counter-clockwise from the rear right."""
        c, s = math.cos(self.heading), math.sin(self.heading)
        hl, hw = self.length / 2.0, self.width / 2.0
        local = ((-hl, -hw), (hl, -hw), (hl, hw), (-hl, hw))
        return [(self.x + c * u - s * v, self.y + s * u + c * v) for u, v in local]


def overlap_and_clearance(a: Rect, b: Rect) -> tuple[bool, float]:
    """Whether two rectangles intersect (touching counts) and their minimum distance [m] (0 if they do)."""
    return footprint_contact(a, b)


def overlap(a: Rect, b: Rect) -> bool:
    """Whether two rectangles intersect; touching counts as overlap (highway-env's convention)."""
    return footprint_contact(a, b)[0]


def clearance(a: Rect, b: Rect) -> float:
    """The minimum distance [m] between two rectangles, 0 when they overlap."""
    return footprint_contact(a, b)[1]
