"""Rectangle footprints: corners, overlap (separating axes) and clearance.

Pure geometry on plain floats, independent of highway-env's collision code so
that the harness can check the simulator against it. A :class:`Rect` is the
footprint of a vehicle of length ``length`` [m] (along its heading) and width
``width`` [m] centred at ``(x, y)`` [m] with heading ``heading`` [rad] — the
same rectangle as highway-env's ``RoadObject.polygon()``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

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


def _frame(r: Rect) -> tuple[float, float, float, float]:
    """(cos, sin, half length, half width) of a rectangle."""
    return math.cos(r.heading), math.sin(r.heading), r.length / 2.0, r.width / 2.0


def _separated(a: Rect, fa: tuple, b: Rect, fb: tuple) -> bool:
    """A gap > 0 on one of the four edge normals (the separating-axis test)."""
    dx, dy = b.x - a.x, b.y - a.y
    ca, sa, la, wa = fa
    cb, sb, lb, wb = fb
    for nx, ny in ((ca, sa), (-sa, ca), (cb, sb), (-sb, cb)):
        ra = la * abs(ca * nx + sa * ny) + wa * abs(ca * ny - sa * nx)
        rb = lb * abs(cb * nx + sb * ny) + wb * abs(cb * ny - sb * nx)
        if abs(dx * nx + dy * ny) - ra - rb > 0.0:
            return True
    return False


def _corner_distance(a: Rect, fa: tuple, b: Rect, fb: tuple) -> float:
    """Smallest distance [m] from a corner of ``a`` to the rectangle ``b``."""
    ca, sa, la, wa = fa
    cb, sb, lb, wb = fb
    best = math.inf
    for u, v in ((-la, -wa), (la, -wa), (la, wa), (-la, wa)):
        dx, dy = a.x + ca * u - sa * v - b.x, a.y + sa * u + ca * v - b.y
        p, q = abs(cb * dx + sb * dy) - lb, abs(cb * dy - sb * dx) - wb
        best = min(best, math.hypot(p if p > 0.0 else 0.0, q if q > 0.0 else 0.0))
    return best


def overlap(a: Rect, b: Rect) -> bool:
    """Whether two rectangles intersect; touching counts as overlap.

    Separating-axis test on the two edge normals of each rectangle, with
    highway-env's convention (a gap > 0 on some axis separates them).
    """
    return not _separated(a, _frame(a), b, _frame(b))


def clearance(a: Rect, b: Rect) -> float:
    """The minimum distance [m] between two rectangles, 0 when they overlap.

    Between disjoint convex polygons the minimum is attained at a corner of
    one of them, so it is the smallest corner-to-rectangle distance both ways.
    """
    fa, fb = _frame(a), _frame(b)
    if not _separated(a, fa, b, fb):
        return 0.0
    return min(_corner_distance(a, fa, b, fb), _corner_distance(b, fb, a, fa))


def overlap_and_clearance(a: Rect, b: Rect) -> tuple[bool, float]:
    """``(overlap(a, b), clearance(a, b))`` with one separating-axis test."""
    fa, fb = _frame(a), _frame(b)
    if not _separated(a, fa, b, fb):
        return True, 0.0
    return False, min(_corner_distance(a, fa, b, fb), _corner_distance(b, fb, a, fa))
