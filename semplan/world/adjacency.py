"""Region adjacency derived from geometry: where can the robot pass directly?

Two regions are adjacent when a robot of radius r can move from one into the
other without crossing a third:

* a nested area and its parent (the fridge area and the kitchen);
* a door's two regions, through that door (open or closed: the door decides
  *when* the move is possible, the spec compiler decides how to model it);
* two regions that are not nested in one another and whose shared boundary
  still has a piece of positive length once every obstacle (walls, furniture)
  is grown by r and every door opening is cut away; for a straight wall this is
  a gap at least 2r wide. Such an open passage has ``door=None``.

Regions share boundary where one's outline lies within ``EDGE_TOLERANCE`` of the
other, so rooms must be drawn to the centre lines of the walls between them.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Sequence

from shapely.ops import unary_union

from semplan.world.model import Adjacency, Door, Obstacle, Region

#: distance (m) under which two outlines count as one shared line
EDGE_TOLERANCE = 1e-6


def ancestors(regions: Sequence[Region], name: str) -> list[str]:
    """The chain of parents of region ``name``, innermost first."""
    by_name = {r.name: r for r in regions}
    chain = []
    parent = by_name[name].parent
    while parent is not None:
        chain.append(parent)
        parent = by_name[parent].parent
    return chain


def open_passage_length(a: Region, b: Region, blocked, door_cut) -> float:
    """How much of the a|b shared boundary a robot centre can stand on, outside door openings."""
    (ax0, ay0, ax1, ay1), (bx0, by0, bx1, by1) = a.polygon.bounds, b.polygon.bounds
    if ax0 > bx1 + EDGE_TOLERANCE or bx0 > ax1 + EDGE_TOLERANCE or ay0 > by1 + EDGE_TOLERANCE or by0 > ay1 + EDGE_TOLERANCE:
        return 0.0  # far apart: skip the geometry, which makes all pairs of a large map slow
    shared = a.polygon.boundary.intersection(b.polygon.buffer(EDGE_TOLERANCE))
    if shared.length <= EDGE_TOLERANCE:
        return 0.0
    return shared.difference(blocked).difference(door_cut).length


def derive_adjacency(
    regions: Sequence[Region], doors: Sequence[Door], obstacles: Sequence[Obstacle], radius: float
) -> tuple[Adjacency, ...]:
    """Every adjacent pair once per way through (a door or an open passage), in declaration order."""
    order = {r.name: i for i, r in enumerate(regions)}
    blocked = unary_union([o.polygon for o in obstacles]).buffer(radius)
    door_cut = unary_union([d.opening.buffer(radius + EDGE_TOLERANCE) for d in doors])
    found: set[tuple[str, str, str | None]] = set()

    def add(a: str, b: str, door: str | None) -> None:
        a, b = sorted((a, b), key=order.__getitem__)
        found.add((a, b, door))

    lineage = {r.name: set(ancestors(regions, r.name)) for r in regions}
    for region in regions:
        if region.parent is not None:
            add(region.parent, region.name, None)
    for i, a in enumerate(regions):
        for b in regions[i + 1:]:
            if a.name in lineage[b.name] or b.name in lineage[a.name]:
                continue
            if open_passage_length(a, b, blocked, door_cut) > EDGE_TOLERANCE:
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
    blocked = unary_union([o.polygon for o in floorplan.obstacles]).buffer(floorplan.robot.radius)

    def joined(regions: Iterable[str], a: str, b: str) -> bool:
        free = unary_union([floorplan.own_space(r) for r in regions]).difference(blocked)
        ends = floorplan.own_space(a), floorplan.own_space(b)
        pieces = getattr(free, "geoms", [free])
        return any(all(piece.intersection(end).area > EDGE_TOLERANCE for end in ends) for piece in pieces)

    found = []
    for a, b in dict.fromkeys((edge.a, edge.b) for edge in floorplan.adjacency):
        if not joined((a, b), a, b):
            thirds = [r for r in floorplan.region_names if r not in (a, b) and joined((a, b, r), a, b)]
            found.append((a, b, thirds))
    return found
