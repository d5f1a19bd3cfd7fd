"""Coverage paths for ``clean``: boustrophedon lanes over the free part of a region.

The free part is what the robot's centre may visit while A(x, y) stays the
region: the region without its nested areas, minus the obstacles grown by the
robot's radius. Lanes are horizontal, one robot diameter apart, and run in
alternating directions so the robot sweeps back and forth like a plough.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon

from semplan.world.model import Floorplan

#: keep lanes this far inside the free space, so their end points are valid for the planner
MARGIN = 0.02


def free_part(floorplan: Floorplan, region: str) -> Polygon:
    radius = floorplan.robot.radius
    area = floorplan.region(region).polygon
    for child in floorplan.regions:
        if child.parent == region:
            area = area.difference(child.polygon)
    grown = [o.polygon.buffer(radius, quad_segs=16) for o in floorplan.obstacles]
    if grown:
        area = area.difference(shapely.union_all(grown))
    return area.buffer(-MARGIN)


def coverage_lanes(floorplan: Floorplan, region: str) -> list[LineString]:
    """The lanes in sweeping order, each oriented the way the robot drives it."""
    free = free_part(floorplan, region)
    if free.is_empty:
        return []
    spacing = 2.0 * floorplan.robot.radius
    xmin, ymin, xmax, ymax = free.bounds
    lanes: list[LineString] = []
    for row, y in enumerate(np.arange(ymin + spacing / 2.0, ymax, spacing)):
        cut = free.intersection(LineString([(xmin - 1.0, y), (xmax + 1.0, y)]))
        pieces = [g for g in getattr(cut, "geoms", [cut]) if isinstance(g, LineString) and g.length > 1e-6]
        pieces.sort(key=lambda g: g.bounds[0], reverse=row % 2 == 1)
        for piece in pieces:
            coords = sorted(piece.coords, key=lambda c: c[0], reverse=row % 2 == 1)
            lanes.append(LineString([coords[0], coords[-1]]))
    return lanes
