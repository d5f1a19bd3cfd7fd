"""One clearance model for the disc robot, shared by the map checks and the motion planner.

The planner tests the robot's centre against the obstacles grown by a polygon
buffer. A buffer puts its arc vertices on the circle, so its chords cut inside
it; growing by ``radius / cos(pi / (4 * QUAD_SEGS))`` puts the chords on the
tangent instead, so the grown polygon holds the exact disc sum (every path the
planner accepts is truly clear) and exceeds it by at most 0.5 % of the radius.

The map checks (door widths, open passages, room for the robot) test the same
grown polygons and ask for ``MIN_GAP`` of free width more, room for the
planner's nodes beside the corners. So a gap is accepted by ``check map``
exactly when the planner can pass it, and the narrowest gap a robot of radius
r passes is :func:`needed_width` (r = 0.25 m: 0.5034 m, 2.01 r).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import shapely
from shapely import STRtree
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

#: how many segments approximate a quarter circle when the obstacles are grown
QUAD_SEGS = 8
#: free width (m) a passage keeps beyond the grown obstacles, so the planner has room to put a node in it
MIN_GAP = 1e-3


def grown_radius(radius: float) -> float:
    """How far the planner grows every obstacle for a robot of ``radius``."""
    return radius / math.cos(math.pi / (4 * QUAD_SEGS)) if radius > 0 else 0.0


def needed_width(radius: float) -> float:
    """The narrowest gap between two obstacles that a robot of ``radius`` can pass."""
    return 2 * grown_radius(radius) + MIN_GAP


def inflate(polygons: Sequence[Polygon], radius: float, quad_segs: int = QUAD_SEGS, outside: bool = True) -> BaseGeometry:
    """The union of ``polygons`` grown by ``radius``: never smaller than the exact disc sum
    when ``outside`` (the planner's model), never larger when not (a lower bound, for benchmarks)."""
    if not len(polygons):
        return shapely.Polygon()
    grown = radius / math.cos(math.pi / (4 * quad_segs)) if outside and radius > 0 else radius
    return shapely.union_all(shapely.buffer(np.asarray(polygons, dtype=object), grown, quad_segs=quad_segs))


class GrownObstacles:
    """The obstacles as the planner sees them, indexed so a check unions only those near what it tests."""

    def __init__(self, polygons: Sequence[Polygon], radius: float):
        self.radius = radius
        self.polygons = list(polygons)
        shapes = np.asarray(self.polygons, dtype=object)
        self._grown = list(shapely.buffer(shapes, grown_radius(radius), quad_segs=QUAD_SEGS)) if self.polygons else []
        self._tree = STRtree(self._grown)
        self._exact_tree = STRtree(self.polygons)

    def near(self, geometry: BaseGeometry) -> list[BaseGeometry]:
        """The grown obstacles that touch ``geometry``, in declaration order."""
        return [self._grown[i] for i in sorted(self._tree.query(geometry, predicate="intersects"))]

    def free_part(self, geometry: BaseGeometry) -> BaseGeometry:
        """``geometry`` minus every grown obstacle: one cheap difference per nearby obstacle, no union."""
        for obstacle in self.near(geometry):
            geometry = geometry.difference(obstacle)
        return geometry

    def blocks(self, geometry: BaseGeometry, margin: float = 0.0) -> bool:
        """Whether some grown obstacle comes within ``margin`` of ``geometry`` (touches it, for 0)."""
        if margin > 0:
            return len(self._tree.query(geometry, predicate="dwithin", distance=margin)) > 0
        return len(self._tree.query(geometry, predicate="intersects")) > 0

    def nearest(self, geometry: BaseGeometry) -> int | None:
        """The index of the obstacle (ungrown) closest to ``geometry``, None without obstacles."""
        if not self.polygons:
            return None
        return int(self._exact_tree.nearest(geometry))
