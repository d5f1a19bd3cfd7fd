"""The abstraction function A(x, y): which region a point of the plane is in.

Rule: among the regions whose closed polygon covers the point (interior or
boundary), the one with the smallest area wins; equal areas go to the region
declared first. So a point in the fridge area is "fridge", not "kitchen", and a
point on the line two rooms share belongs to the smaller room. Outside every
region the answer is None.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import shapely
import shapely
from shapely import STRtree
from shapely.geometry import Point, Polygon
from shapely.geometry.base import BaseGeometry
from shapely.ops import polylabel, unary_union

if TYPE_CHECKING:
    from semplan.world.model import Obstacle, Region

#: areas below this (m^2) count as empty
AREA_TOLERANCE = 1e-6
#: polylabel stops refining once it is this close (m) to the best point
_POLE_PRECISION = 1e-3


class RegionIndex:
    """An R-tree over the region polygons, so a point query touches only candidates."""

    def __init__(self, regions: Sequence[Region]):
        self._regions = tuple(regions)
        self._tree = STRtree([r.polygon for r in self._regions])
        # rank = position in the (area, declaration order) ordering; lower wins
        order = sorted(range(len(self._regions)), key=lambda i: (self._regions[i].polygon.area, i))
        self._rank = {index: rank for rank, index in enumerate(order)}

    def locate(self, x: float, y: float) -> str | None:
        hits = self._tree.query(Point(x, y), predicate="covered_by")
        if len(hits) == 0:
            return None
        return self._regions[min(hits, key=self._rank.__getitem__)].name

    def locate_all(self, points: Sequence[tuple[float, float]]) -> list[str | None]:
        """``locate`` of each point, in one query of the tree (a drive asks for hundreds at a time)."""
        found: list[int | None] = [None] * len(points)
        if not points:
            return []
        queried, hits = self._tree.query(shapely.points(points), predicate="covered_by")
        for i, hit in zip(queried.tolist(), hits.tolist()):
            best = found[i]
            if best is None or self._rank[hit] < self._rank[best]:
                found[i] = hit
        return [None if i is None else self._regions[i].name for i in found]

    def own_space(self, name: str) -> BaseGeometry:
        """The points that ``locate`` maps to ``name``: its polygon minus every region that outranks it."""
        index = next(i for i, r in enumerate(self._regions) if r.name == name)
        polygon = self._regions[index].polygon
        winners = [
            self._regions[i].polygon
            for i in self._tree.query(polygon, predicate="intersects")
            if self._rank[i] < self._rank[index]
        ]
        return polygon.difference(unary_union(winners)) if winners else polygon


def free_point(index: RegionIndex, name: str, obstacles: Sequence[Obstacle], clearance: float) -> tuple[float, float]:
    """The pole of inaccessibility of the region's own space minus obstacles grown by ``clearance``
    (as the planner grows them, semplan.world.clearance).

    Falls back to no clearance when the grown obstacles leave nothing; the pole
    is an interior point of the remaining space, so unlike a centroid it lies
    inside non-convex rooms and outside nested areas.
    """
    from semplan.world.clearance import inflate

    space = index.own_space(name)
    # only the obstacles that can reach the region once grown: a map of 1,000 rooms has thousands
    reach = shapely.box(*space.bounds).buffer(2 * clearance)
    shapes = [o.polygon for o in obstacles]
    polygons = [p for p, near in zip(shapes, shapely.intersects(shapes, reach)) if near] if shapes else []
    for margin in (clearance, 0.0) if clearance > 0 else (0.0,):
        free = space.difference(inflate(polygons, margin) if margin > 0 else unary_union(polygons))
        part = _largest_polygon(free)
        if part is None:
            continue
        pole = polylabel(part, tolerance=_POLE_PRECISION)
        if index.locate(pole.x, pole.y) == name:
            return (pole.x, pole.y)
    raise ValueError(f"region {name!r} has no free space")


def _largest_polygon(geometry: BaseGeometry) -> Polygon | None:
    """The biggest polygon piece of a geometry (first of equals), None when it has no area."""
    pieces = [geometry] if isinstance(geometry, Polygon) else list(getattr(geometry, "geoms", ()))
    parts = [p for p in pieces if isinstance(p, Polygon) and p.area > AREA_TOLERANCE]
    if not parts:
        return None
    return max(parts, key=lambda p: p.area)
