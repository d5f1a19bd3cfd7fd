"""Moves that stay in the regions the controller chose.

A controller that changes ``location`` from A to an adjacent B has promised
that the robot is first in A and then in B: a path that clips a third region
is a transition the controller never chose, and a rule about that region
("always avoid kitchen") is broken in the world while the controller keeps it
(docs/simulation.md). This module gives the planner the space such a move may
use, the points the abstraction A(x, y) maps to one of the allowed regions
(:class:`RegionCorridor`, used by :meth:`semplan.motion.roadmap.Roadmap.within`),
and the points a move aims at (:class:`MoveGeometry`): just past the way into
the target region rather than one fixed point at its far end, and near enough
to a door to work it.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import shapely
from shapely.geometry import Point
from shapely.geometry.base import BaseGeometry
from shapely.ops import nearest_points, unary_union

from semplan.motion.space import Segments, inflate
from semplan.world.model import Floorplan

Coordinate = tuple[float, float]

#: how much farther (m) than the robot's radius a goal point keeps from obstacles, so the planner accepts it
GOAL_MARGIN = 0.02
#: goal points lie this far (m) inside the space they are chosen from, not on its edge
INSET = 1e-3
#: areas (m^2) below this count as empty
TINY = 1e-6
#: how far past a door opening (beyond its radius) the robot must be to have "passed" the door: where moves
#: into a region arrive (``MoveGeometry.clear_of_doors``), in the simulated house and in the travel costs alike
PASS_CLEARANCE = 0.3


class RegionCorridor:
    """The points A(x, y) maps into ``regions`` (their own spaces, nested areas cut out), as a filter."""

    def __init__(self, floorplan: Floorplan, regions: Iterable[str]):
        self.regions = frozenset(regions)
        self.space = unary_union([floorplan.own_space(name) for name in sorted(self.regions)])
        shapely.prepare(self.space)

    def points_inside(self, points: np.ndarray) -> np.ndarray:
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        return shapely.intersects_xy(self.space, points[:, 0], points[:, 1])

    def segments_inside(self, segments: Segments) -> np.ndarray:
        return shapely.covers(self.space, segments.lines)


class CorridorChecker:
    """A validity checker that also keeps the robot's centre inside a corridor; all else as ``base``."""

    def __init__(self, base, corridor: RegionCorridor):
        self.base = base
        self.corridor = corridor

    def __getattr__(self, name: str):
        return getattr(self.base, name)

    def points_valid(self, points: np.ndarray) -> np.ndarray:
        valid = self.base.points_valid(points)
        if valid.any():
            valid[valid] = self.corridor.points_inside(np.asarray(points, dtype=float).reshape(-1, 2)[valid])
        return valid

    def segments_valid(self, segments: Segments) -> np.ndarray:
        valid = self.base.segments_valid(segments)
        if valid.any():
            valid[valid] = self.corridor.segments_inside(segments[valid])
        return valid


class MoveGeometry:
    """Where a move into a region aims, where a door is worked from, and why a way is impassable.

    Built once per floorplan; the spaces it derives are cached per region.
    ``clear_of_doors`` is how far past a door opening (beyond the robot's
    radius) an arrival point lies, so the robot has passed the door when it
    arrives.
    """

    def __init__(self, floorplan: Floorplan, clear_of_doors: float = 0.0):
        self.floorplan = floorplan
        self.radius = floorplan.robot.radius
        self.clear_of_doors = clear_of_doors
        obstacles = [o.polygon for o in floorplan.obstacles]
        #: obstacles grown a little beyond what the planner's checker grows them by
        self.grown = inflate(obstacles, self.radius + GOAL_MARGIN)
        #: obstacles grown by exactly the radius: what a way needs to be passable at all
        self.exact = unary_union(obstacles).buffer(self.radius) if obstacles else shapely.Polygon()
        self.bare = unary_union(obstacles) if obstacles else shapely.Polygon()
        self._arrival: dict[str, BaseGeometry] = {}

    # -- where a move aims ----------------------------------------------------

    def arrival_points(self, origin: str | None, target: str, start: Coordinate) -> list[Coordinate]:
        """Goal points in ``target`` for a move from ``origin``: one per way in, nearest to where the robot is.

        Each point is the point of the target's arrival space (the disc inside
        the target, clear of obstacles, past every door) nearest to the spot of
        the way in that is nearest to ``start``.
        """
        space = self.arrival_space(target)
        found: list[Coordinate] = []
        for _, gate in self.gateways(origin, target):
            if gate.is_empty or space.is_empty:
                continue
            spot = nearest_points(gate, Point(start))[0]
            point = nearest_points(space, spot)[0]
            xy = (float(point.x), float(point.y))
            if xy not in found:
                found.append(xy)
        return found

    def way_in(self, planner, start: Coordinate, origin: str | None, target: str,
               closed_doors: frozenset[str] = frozenset()):
        """The shortest of the planner's paths from ``start`` to the arrival points of ``target`` (one per way in), or None.

        ``planner`` is the roadmap already cut down to the regions the move may
        use (:meth:`semplan.motion.roadmap.Roadmap.within`).
        """
        routes = [route for goal in self.arrival_points(origin, target, start)
                  if (route := planner.plan(start, goal, closed_doors)) is not None]
        return min(routes, key=lambda r: r.length) if routes else None

    def arrival_space(self, target: str) -> BaseGeometry:
        """Where a robot that has arrived in ``target`` may stand, relaxed step by step when a region is tight."""
        if target not in self._arrival:
            own = self.floorplan.own_space(target)
            doors = unary_union(
                [d.opening.buffer(self.radius + self.clear_of_doors + GOAL_MARGIN) for d in self.floorplan.doors]
            )
            inner = own.buffer(-self.radius).difference(self.grown)
            free = own.difference(self.grown)
            for candidate in (inner.difference(doors), free.difference(doors), inner, free):
                if candidate.area > TINY:
                    inset = candidate.buffer(-INSET)
                    self._arrival[target] = inset if inset.area > TINY else candidate
                    break
            else:
                self._arrival[target] = own
        return self._arrival[target]

    def gateways(self, origin: str | None, target: str) -> list[tuple[str, BaseGeometry]]:
        """The ways from ``origin`` into ``target``, named: door openings, open passages, a nested area's edge.

        When the two are not adjacent (or ``origin`` is unknown), the target's whole outline.
        """
        found: list[tuple[str, BaseGeometry]] = []
        for edge in self.floorplan.adjacency if origin is not None else ():
            if {edge.a, edge.b} != {origin, target}:
                continue
            if edge.door is not None:
                found.append((edge.door, self.floorplan.door(edge.door).opening))
                continue
            shared = self.shared_edge(origin, target)
            usable = shared.difference(self.exact)
            found.append((f"the passage between {origin} and {target}", usable if usable.length > TINY else shared))
        if not found:
            found.append((f"the edge of {target}", self.floorplan.own_space(target).boundary))
        return found

    def shared_edge(self, a: str, b: str) -> BaseGeometry:
        """The line along which the own spaces of ``a`` and ``b`` meet, or else their outlines do.

        The outlines may meet where the own spaces do not: an area nested in
        ``b`` can cover the whole line ``a`` shares with ``b``.
        """
        plan = self.floorplan
        for one, other in ((plan.own_space(a), plan.own_space(b)), (plan.region(a).polygon, plan.region(b).polygon)):
            shared = one.boundary.intersection(other.buffer(1e-6))
            if shared.length > TINY:
                return shared
        return shared

    # -- working a door or an object --------------------------------------------

    def reach_point(self, region: str, target: BaseGeometry, start: Coordinate, reach: float) -> Coordinate | None:
        """The point of ``region`` nearest to ``start`` from which ``target`` is within ``reach`` of the
        robot's edge and the disc stays off it; None when the region has no such point."""
        own = self.floorplan.own_space(region)
        near = target.buffer(self.radius + reach).difference(target.buffer(self.radius + GOAL_MARGIN))
        space = own.intersection(near).difference(self.grown).buffer(-INSET)
        if space.area <= TINY:
            return None
        point = nearest_points(space, Point(start))[0]
        return (float(point.x), float(point.y))

    # -- why there is no way ------------------------------------------------------

    def why_impassable(self, origin: str | None, target: str, closed_doors: frozenset[str]) -> list[str]:
        """What is wrong with the ways from ``origin`` into ``target``: closed doors, gaps too narrow."""
        need = 2 * self.radius
        reasons = []
        for name, gate in self.gateways(origin, target):
            if name in closed_doors:
                reasons.append(f"{name} is closed")
                continue
            widest = max((piece.length for piece in _lines(gate.difference(self.bare))), default=0.0)
            if widest < need:
                reasons.append(f"{name} leaves {widest:.2f} m free, the robot needs {need:.2f} m")
        return reasons


def _lines(geometry: BaseGeometry) -> list:
    return [g for g in shapely.get_parts(geometry) if g.geom_type == "LineString"] if not geometry.is_empty else []


def regions_along(floorplan: Floorplan, path, step: float = 0.05) -> list[str]:
    """The regions A(x, y) a path passes, in order, each once per visit."""
    found: list[str] = []
    count = max(int(path.length / step), 1)
    for s in np.linspace(0.0, path.length, count + 1):
        region = floorplan.abstraction(*path.point_at(float(s)))
        if region is not None and (not found or found[-1] != region):
            found.append(region)
    return found
