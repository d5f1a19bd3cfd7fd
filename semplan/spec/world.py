"""What the compiler knows about the house: from a floorplan or from declarations.

Both sources end up as one :class:`World`, so the rule compiler does not care
whether the regions came from ``maps/house.yaml`` or from ``regions a, b``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from shapely.geometry import Polygon
from shapely.ops import unary_union

from semplan.errors import SemplanError, SourceSpan
from semplan.world.abstraction import RegionIndex
from semplan.world.model import Floorplan


#: how far "near R" reaches beyond R's own neighbours, in metres (about a robot's reach and a step)
NEAR_METRES = 1.0
#: the smallest overlap (square metres) that puts a region "between" two others; shared walls have none
OVERLAP_M2 = 1e-6


@dataclass
class World:
    regions: list[str] = field(default_factory=list)
    #: regions that are rooms (not areas nested in a room); "any room" ranges over these
    rooms: list[str] = field(default_factory=list)
    #: undirected connections (a, b, door or None), each pair once
    connections: list[tuple[str, str, str | None]] = field(default_factory=list)
    #: doors and containers in declaration order, with their initial state
    openables: dict[str, bool] = field(default_factory=dict)
    #: "door" or "container" per openable
    openable_kind: dict[str, str] = field(default_factory=dict)
    objects: dict[str, str] = field(default_factory=dict)
    #: the region each container stands in, and the two regions each door joins
    container_region: dict[str, str] = field(default_factory=dict)
    door_joins: dict[str, tuple[str, str]] = field(default_factory=dict)
    #: the smallest region each nested area lies in (rooms have none)
    parent: dict[str, str] = field(default_factory=dict)
    #: where each world name was defined (map or spec), for generated clauses
    origins: dict[str, SourceSpan | None] = field(default_factory=dict)
    #: each region's polygon (metres), when a map gives them: the locatives between, within and near use them
    shapes: dict[str, Polygon] = field(default_factory=dict)
    #: the region holding the robot's start position, when a map says so
    start_region: str | None = None
    map_path: str | None = None

    def names(self) -> set[str]:
        return set(self.regions) | set(self.openables) | set(self.objects)

    def kind_of(self, name: str) -> str | None:
        if name in self.openable_kind:
            return self.openable_kind[name]
        if name in self.objects:
            return "object"
        if name in self.regions:
            return "region"
        return None

    def inside(self, region: str) -> list[str]:
        """The region and every area nested in it, at any depth, in map order."""
        return [r for r in self.regions if self._ancestry(r, region)]

    def _ancestry(self, region: str, ancestor: str) -> bool:
        while region != ancestor:
            if region not in self.parent:
                return False
            region = self.parent[region]
        return True

    def region_of(self, name: str) -> str | None:
        """Where a container stands or an object lies (an object in a container: the container's region)."""
        if name in self.container_region:
            return self.container_region[name]
        place = self.objects.get(name)
        return self.container_region.get(place, place)

    def reach(self, name: str) -> list[str]:
        """The regions from which the robot can work a door (both sides), a container or an object."""
        if name in self.door_joins:
            return list(self.door_joins[name])
        region = self.region_of(name)
        return [region] if region is not None else []

    def members(self, what: str) -> list[str]:
        """The doors, containers or objects of the world, in map order."""
        if what == "object":
            return list(self.objects)
        return [n for n, kind in self.openable_kind.items() if kind == what]

    def lies_in(self, name: str, place: str) -> bool:
        """Whether a door, container or object is in ``place``: a container (objects), or a region, nested areas included."""
        if place in self.container_region:
            return self.objects.get(name) == place
        if name in self.door_joins:
            return any(self._ancestry(r, place) for r in self.door_joins[name])
        region = self.region_of(name)
        return region is not None and self._ancestry(region, place)

    def beside(self, region: str) -> list[str]:
        """The regions other than ``region``, the areas nested in it and the regions it is nested in."""
        return [r for r in self.regions if not self._ancestry(r, region) and not self._ancestry(region, r)]

    def between(self, a: str, b: str) -> list[str]:
        """The regions beside both whose area overlaps the convex hull of the two (docs/language.md, "Locatives")."""
        hull = unary_union([self.shapes[a], self.shapes[b]]).convex_hull
        return [r for r in self.beside(a) if r in self.beside(b)
                and self.shapes[r].intersection(hull).area > OVERLAP_M2]

    def within(self, metres: float, region: str) -> list[str]:
        """The regions beside ``region`` whose polygon comes within ``metres`` of its polygon."""
        shape = self.shapes[region]
        return [r for r in self.beside(region) if self.shapes[r].distance(shape) <= metres]

    def near(self, region: str) -> list[str]:
        """The regions beside ``region`` that adjoin it (a passage or a door) or lie within NEAR_METRES of it."""
        adjoining = set(self.neighbours()[region])
        close = set(self.within(NEAR_METRES, region))
        return [r for r in self.beside(region) if r in adjoining or r in close]

    def neighbours(self) -> dict[str, list[str]]:
        """Adjacent regions of each region, in a stable order."""
        result: dict[str, list[str]] = {r: [] for r in self.regions}
        for a, b, _door in self.connections:
            if b not in result[a]:
                result[a].append(b)
            if a not in result[b]:
                result[b].append(a)
        return result

    def add_connection(self, a: str, b: str, door: str | None) -> None:
        self.connections.append((a, b, door))


def world_from_floorplan(plan: Floorplan, map_path: str) -> World:
    world = World(map_path=map_path)
    for region in plan.regions:
        world.regions.append(region.name)
        if region.kind == "room":
            world.rooms.append(region.name)
        if region.parent is not None:
            world.parent[region.name] = region.parent
        world.origins[region.name] = region.origin
        world.shapes[region.name] = region.polygon
    seen: set[frozenset[str]] = set()
    for adj in plan.adjacency:
        key = frozenset((adj.a, adj.b))
        if key in seen or adj.a == adj.b:
            continue
        seen.add(key)
        world.add_connection(adj.a, adj.b, adj.door)
    for door in plan.doors:
        world.openables[door.name] = door.initially_open
        world.openable_kind[door.name] = "door"
        world.door_joins[door.name] = tuple(door.joins)
        world.origins[door.name] = door.origin
    for container in plan.containers:
        world.openables[container.name] = container.initially_open
        world.openable_kind[container.name] = "container"
        world.container_region[container.name] = container.region
        world.origins[container.name] = container.origin
    for obj in plan.objects:
        world.objects[obj.name] = obj.location
        world.origins[obj.name] = obj.origin
    for container in plan.containers:
        for held in container.holds:
            world.objects.setdefault(held, container.name)
    world.start_region = _region_at(plan, plan.robot.start)
    return world


def _region_at(plan: Floorplan, point: tuple[float, float]) -> str:
    """The region the abstraction function assigns to ``point`` (the fridge area, not the kitchen)."""
    region = RegionIndex(plan.regions).locate(*point)
    if region is None:
        raise SemplanError(f"{plan.path}: the robot's start position {tuple(point)} lies in no region")
    return region
