"""Region adjacency derived from geometry: where can the robot pass directly?

Two regions are adjacent when a robot of radius r can move from one into the
other without crossing a third:

* a nested area and its parent (the fridge area and the kitchen);
* a door's two regions, through that door (open or closed: the door decides
  *when* the move is possible, the spec compiler decides how to model it);
* two regions that are not nested in one another and whose shared boundary
  still has a piece longer than ``MIN_GAP`` once every obstacle (walls,
  furniture) is grown as the planner grows it (semplan.world.clearance) and
  every door opening is cut away; for a straight wall this is a gap at least
  ``needed_width(r)`` (about 2.01 r) wide. Such an open passage has ``door=None``.

Regions share boundary where one's outline lies within ``EDGE_TOLERANCE`` of the
other, so rooms must be drawn to the centre lines of the walls between them.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Sequence

import shapely
from shapely import STRtree

from semplan.world.clearance import MIN_GAP, GrownObstacles, grown_radius
from semplan.world.model import Adjacency, Door, Obstacle, Region

#: distance (m) under which two outlines count as one shared line
EDGE_TOLERANCE = 1e-6


def ancestors(regions: Sequence[Region]) -> dict[str, list[str]]:
    """The chain of parents of every region, innermost first."""
    parent_of = {r.name: r.parent for r in regions}
    chains = {}
    for region in regions:
        chain, parent = [], region.parent
        while parent is not None:
            chain.append(parent)
            parent = parent_of[parent]
        chains[region.name] = chain
    return chains


def open_passage_length(a: Region, b: Region, grown: GrownObstacles, door_cuts: STRtree) -> float:
    """How much of the a|b shared boundary a robot centre can stand on, outside door openings."""
    (ax0, ay0, ax1, ay1), (bx0, by0, bx1, by1) = a.polygon.bounds, b.polygon.bounds
    if ax0 > bx1 + EDGE_TOLERANCE or bx0 > ax1 + EDGE_TOLERANCE or ay0 > by1 + EDGE_TOLERANCE or by0 > ay1 + EDGE_TOLERANCE:
        return 0.0  # far apart: skip the geometry, which makes all pairs of a large map slow
    shared = a.polygon.boundary.intersection(b.polygon.buffer(EDGE_TOLERANCE))
    if shared.length <= EDGE_TOLERANCE:
        return 0.0
    free = grown.free_part(shared)
    for i in sorted(door_cuts.query(free, predicate="intersects")):
        free = free.difference(door_cuts.geometries[i])
    return free.length


def touching_pairs(regions: Sequence[Region]) -> list[tuple[int, int]]:
    """Index pairs ``i < j`` of regions whose outlines come within EDGE_TOLERANCE, from an R-tree:
    the only pairs that can share boundary or overlap."""
    polygons = [r.polygon for r in regions]
    first, second = STRtree(polygons).query(polygons, predicate="dwithin", distance=EDGE_TOLERANCE)
    return sorted({(int(i), int(j)) for i, j in zip(first, second) if i < j})


def derive_adjacency(
    regions: Sequence[Region], doors: Sequence[Door], obstacles: Sequence[Obstacle], radius: float,
    grown: GrownObstacles | None = None,
) -> tuple[Adjacency, ...]:
    """Every adjacent pair once per way through (a door or an open passage), in declaration order.

    Obstacles are grown by the planner's clearance model (semplan.world.clearance),
    and an open passage needs MIN_GAP of free length, so every passage found here
    is one the planner can use.
    """
    order = {r.name: i for i, r in enumerate(regions)}
    grown = GrownObstacles([o.polygon for o in obstacles], radius)
    door_cuts = STRtree([d.opening.buffer(grown_radius(radius) + EDGE_TOLERANCE) for d in doors])
    found: set[tuple[str, str, str | None]] = set()

    def add(a: str, b: str, door: str | None) -> None:
        a, b = sorted((a, b), key=order.__getitem__)
        found.add((a, b, door))

    lineage = {name: set(chain) for name, chain in ancestors(regions).items()}
    for region in regions:
        if region.parent is not None:
            add(region.parent, region.name, None)
    for i, j in touching_pairs(regions):
        a, b = regions[i], regions[j]
        if a.name in lineage[b.name] or b.name in lineage[a.name]:
            continue
        if open_passage_length(a, b, grown, door_cuts) > MIN_GAP:
            add(a.name, b.name, None)
    for door in doors:
        add(door.joins[0], door.joins[1], door.name)
    return tuple(
        Adjacency(a, b, door)
        for a, b, door in sorted(found, key=lambda t: (order[t[0]], order[t[1]], t[2] or ""))
    )


def reachable(adjacency: Iterable[Adjacency], start: str) -> set[str]:
    """Regions reachable from ``start`` when every door counts as passable."""
    graph: dict[str, set[str]] = {}
    for edge in adjacency:
        graph.setdefault(edge.a, set()).add(edge.b)
        graph.setdefault(edge.b, set()).add(edge.a)
    seen, queue = {start}, deque([start])
    while queue:
        for other in graph.get(queue.popleft(), ()):
            if other not in seen:
                seen.add(other)
                queue.append(other)
    return seen


def adjacent_only_through(floorplan) -> list[tuple[str, str, list[str]]]:
    """Adjacent pairs no robot can pass between without entering a third region, with the regions that would do.

    A move the controller chooses between adjacent regions plans inside the two
    of them only (semplan.motion.regions), so such a move always fails. The
    test is geometric: the points A(x, y) maps to either region, minus the
    obstacles grown by the robot's radius, must hold one connected piece that
    reaches into both.
    """
    grown = GrownObstacles([o.polygon for o in floorplan.obstacles], floorplan.robot.radius)

    def joined(regions: Iterable[str], a: str, b: str) -> bool:
        free = grown.free_part(shapely.union_all([floorplan.own_space(r) for r in regions]))
        ends = floorplan.own_space(a), floorplan.own_space(b)
        pieces = getattr(free, "geoms", [free])
        return any(all(piece.intersection(end).area > EDGE_TOLERANCE for end in ends) for piece in pieces)

    found = []
    for a, b in dict.fromkeys((edge.a, edge.b) for edge in floorplan.adjacency):
        if not joined((a, b), a, b):
            thirds = [r for r in floorplan.region_names if r not in (a, b) and joined((a, b, r), a, b)]
            found.append((a, b, thirds))
    return found
