"""Why the planner found no path: the start or goal is not free, closed doors cut every
route, a door or wall gap is too narrow for the robot (and by how much), or the roadmap
missed a route that exists.

The answer comes from exact geometry, not from the roadmap: the free space (the
box minus the obstacles grown as :mod:`semplan.world.clearance` says) is split
into its connected pieces, with and without the closed doors, and the start's
piece is compared with the goal's.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import shapely
from shapely.geometry import Point
from shapely.geometry.base import BaseGeometry

from semplan.world.adjacency import EDGE_TOLERANCE, ancestors, touching_pairs
from semplan.world.clearance import grown_radius, needed_width
from semplan.world.model import Floorplan

#: how many too-narrow gaps a reason names at most (the narrowest shortfalls first)
MAX_GAPS_NAMED = 3


@dataclass(frozen=True)
class NarrowGap:
    """A door or wall gap the robot does not fit through."""

    #: the door's name, or "a|b" for a gap in the wall between regions a and b
    where: str
    door: bool
    width: float
    needed: float

    @property
    def short_by(self) -> float:
        return self.needed - self.width

    def describe(self) -> str:
        what = f"door '{self.where}'" if self.door else "the gap between '{}' and '{}'".format(*self.where.split("|"))
        return f"{what} is {self.width:.4g} m wide; the robot needs {self.needed:.4g} m ({self.short_by:.3g} m more)"


@dataclass(frozen=True)
class NoPath:
    """The reason for a "no path": ``kind`` for programs, ``message`` for people."""

    #: start-blocked, goal-blocked, closed-doors, too-narrow, sealed or roadmap
    kind: str
    message: str
    #: the closed doors that cut every route (kind closed-doors)
    doors: tuple[str, ...] = ()
    #: the gaps too narrow for the robot (kind too-narrow), narrowest shortfall first
    gaps: tuple[NarrowGap, ...] = ()

    def to_json(self) -> dict:
        data = asdict(self)
        data["gaps"] = [dict(asdict(g), short_by=g.short_by) for g in self.gaps]
        data["doors"] = list(self.doors)
        return data


def explain(floorplan: Floorplan, obstacles: BaseGeometry, box: BaseGeometry, start, goal,
            closed_doors: frozenset[str], samples: int) -> NoPath:
    """Why no path joins ``start`` to ``goal`` among the grown ``obstacles`` inside ``box``."""
    radius = floorplan.robot.radius
    for name, point in (("start", start), ("goal", goal)):
        blocked = _why_not_free(floorplan, obstacles, box, point, name)
        if blocked:
            return NoPath(f"{name}-blocked", blocked)
    free = box.difference(obstacles)
    if _same_piece(_cut(free, floorplan, closed_doors), start, goal):
        return NoPath(
            "roadmap",
            f"a route exists but the roadmap ({samples} samples) did not find it; build it with more samples",
        )
    if _same_piece(free, start, goal):
        needed = tuple(d for d in sorted(closed_doors) if _same_piece(_cut(free, floorplan, closed_doors - {d}), start, goal))
        doors = needed or tuple(sorted(closed_doors & {d.name for d in floorplan.doors}))
        which = ", ".join(doors)
        return NoPath("closed-doors", f"closed door(s) {which} cut every route" + (" (opening one would do)" if needed else ""), doors=doors)
    gaps = narrow_gaps(floorplan)
    if gaps:
        named = "; ".join(g.describe() for g in gaps[:MAX_GAPS_NAMED])
        return NoPath("too-narrow", f"no route is wide enough for the robot (radius {radius:g} m): {named}", gaps=tuple(gaps))
    a, b = floorplan.abstraction(*start), floorplan.abstraction(*goal)
    return NoPath("sealed", f"walls and furniture leave no way from '{a}' to '{b}' for the robot (radius {radius:g} m)")


def narrow_gaps(floorplan: Floorplan) -> list[NarrowGap]:
    """Every door and wall gap between two regions that is open but narrower than the robot needs."""
    radius = floorplan.robot.radius
    needed = needed_width(radius)
    solid = shapely.union_all([o.polygon for o in floorplan.obstacles])
    found = []
    for door in floorplan.doors:
        width = _widest_piece(door.opening.difference(solid))
        if width < needed:
            found.append(NarrowGap(door.name, True, width, needed))
    regions = floorplan.regions
    lineage = {name: set(chain) for name, chain in ancestors(regions).items()}
    door_cut = shapely.union_all([d.opening.buffer(grown_radius(radius)) for d in floorplan.doors])
    for i, j in touching_pairs(regions):
        a, b = regions[i], regions[j]
        if a.name in lineage[b.name] or b.name in lineage[a.name]:
            continue
        shared = a.polygon.boundary.intersection(b.polygon.buffer(EDGE_TOLERANCE))
        width = _widest_piece(shared.difference(solid).difference(door_cut))
        if 0 < width < needed:
            found.append(NarrowGap(f"{a.name}|{b.name}", False, width, needed))
    return sorted(found, key=lambda g: (g.short_by, g.where))


def _why_not_free(floorplan: Floorplan, obstacles: BaseGeometry, box: BaseGeometry, point, name: str) -> str | None:
    x, y = point
    centre = Point(x, y)
    if not box.covers(centre) or floorplan.abstraction(x, y) is None:
        return f"the {name} ({x:g}, {y:g}) is outside every region"
    if not obstacles.intersects(centre):
        return None
    nearest = min(floorplan.obstacles, key=lambda o: o.polygon.distance(centre))
    gap = nearest.polygon.distance(centre)
    radius = floorplan.robot.radius
    how = "would overlap" if gap < radius else "comes too close to"
    return (
        f"at the {name} ({x:g}, {y:g}) the robot (radius {radius:g} m) {how} {nearest.kind} '{nearest.name}' "
        f"({gap:.3g} m away; it needs {grown_radius(radius):.4g} m)"
    )


def _cut(free: BaseGeometry, floorplan: Floorplan, closed: frozenset[str]) -> BaseGeometry:
    """The free space split along the openings of the closed doors."""
    lines = [d.opening for d in floorplan.doors if d.name in closed]
    return free.difference(shapely.union_all(lines).buffer(1e-9)) if lines else free


def _same_piece(pieces: BaseGeometry, start, goal) -> bool:
    """Whether ``start`` and ``goal`` lie in one connected piece of ``pieces``."""
    for piece in shapely.get_parts(pieces):
        if piece.covers(Point(start)) and piece.covers(Point(goal)):
            return True
    return False


def _widest_piece(line: BaseGeometry) -> float:
    lengths = shapely.length(shapely.get_parts(line))
    return float(np.max(lengths)) if len(lengths) else 0.0
