"""The typed floorplan: what the loader produces and every later stage reads.

Regions may nest (the fridge area inside the kitchen). The abstraction function
maps a point to the smallest-area region containing it, so a point in the fridge
area is "fridge", not "kitchen"; adjacency is derived from geometry.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from shapely.geometry import LineString, Polygon

from semplan.errors import SourceSpan
from semplan.world.abstraction import RegionIndex, free_point


@dataclass(frozen=True)
class Region:
    name: str
    polygon: Polygon
    #: "room" for a top-level region, "area" for one nested inside another region
    kind: str
    #: the smallest region that contains this one, or None for a room
    parent: str | None = None
    origin: SourceSpan | None = None


@dataclass(frozen=True)
class Door:
    """A door in a wall gap; ``opening`` is the segment (or thin polygon) a robot passes through."""

    name: str
    joins: tuple[str, str]
    opening: LineString | Polygon
    initially_open: bool = True
    origin: SourceSpan | None = None


@dataclass(frozen=True)
class Container:
    """Something that opens and holds objects (the fridge); it sits in a region."""

    name: str
    region: str
    initially_open: bool = False
    holds: tuple[str, ...] = ()
    origin: SourceSpan | None = None


@dataclass(frozen=True)
class WorldObject:
    """A graspable object; ``location`` names the region or container it starts in."""

    name: str
    location: str
    position: tuple[float, float] | None = None
    origin: SourceSpan | None = None


@dataclass(frozen=True)
class Obstacle:
    name: str
    polygon: Polygon
    #: "wall" or "furniture"
    kind: str = "furniture"
    origin: SourceSpan | None = None


@dataclass(frozen=True)
class Robot:
    radius: float
    start: tuple[float, float]
    speed: float = 0.5


@dataclass(frozen=True)
class Adjacency:
    """Regions ``a`` and ``b`` connect directly; through ``door`` when one lies between them."""

    a: str
    b: str
    door: str | None = None


@dataclass
class Floorplan:
    path: str
    regions: tuple[Region, ...]
    doors: tuple[Door, ...] = ()
    containers: tuple[Container, ...] = ()
    objects: tuple[WorldObject, ...] = ()
    obstacles: tuple[Obstacle, ...] = ()
    robot: Robot = field(default_factory=lambda: Robot(0.2, (0.0, 0.0)))
    adjacency: tuple[Adjacency, ...] = ()
    #: the map's timed actions (``actions:``): name -> seconds; each runs as a generic action in the house
    action_seconds: Mapping[str, float] = field(default_factory=dict)
    #: built on first use, so a Floorplan made by hand works like a loaded one
    _index: RegionIndex | None = field(default=None, init=False, repr=False, compare=False)
    _free_points: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def region(self, name: str) -> Region:
        return _named(self.regions, name)

    def door(self, name: str) -> Door:
        return _named(self.doors, name)

    def container(self, name: str) -> Container:
        return _named(self.containers, name)

    def world_object(self, name: str) -> WorldObject:
        return _named(self.objects, name)

    def abstraction(self, x: float, y: float) -> str | None:
        """The smallest-area region whose closed polygon covers (x, y); None outside all regions.

        Equal areas go to the region declared first (see semplan.world.abstraction).
        """
        return self._region_index().locate(x, y)

    def abstraction_of_points(self, points: Sequence[tuple[float, float]]) -> list[str | None]:
        """``abstraction`` of each point, answered together."""
        return self._region_index().locate_all(points)

    def own_space(self, name: str):
        """The points the abstraction maps to ``name``: its polygon without the regions nested in it."""
        self.region(name)
        return self._region_index().own_space(name)

    def free_point_in_region(self, name: str, clearance: float | None = None) -> tuple[float, float]:
        """A deterministic point p with abstraction(p) == name, ``clearance`` (default: the
        robot radius) away from obstacles when the region allows it."""
        self.region(name)
        margin = self.robot.radius if clearance is None else clearance
        key = (name, margin)
        if key not in self._free_points:
            self._free_points[key] = free_point(self._region_index(), name, self.obstacles, margin)
        return self._free_points[key]

    def neighbours(self, name: str) -> list[Adjacency]:
        """The ways out of region ``name``, each turned so that ``a == name``."""
        self.region(name)
        out = []
        for edge in self.adjacency:
            if edge.a == name:
                out.append(edge)
            elif edge.b == name:
                out.append(Adjacency(name, edge.a, edge.door))
        return out

    def _region_index(self) -> RegionIndex:
        if self._index is None:
            self._index = RegionIndex(self.regions)
        return self._index

    @property
    def region_names(self) -> tuple[str, ...]:
        return tuple(r.name for r in self.regions)

    @property
    def openables(self) -> tuple[str, ...]:
        """Names of everything that opens and closes: doors and containers."""
        return tuple(d.name for d in self.doors) + tuple(c.name for c in self.containers)


def _named(items, name: str):
    """The item called ``name``; KeyError when there is none."""
    for item in items:
        if item.name == name:
            return item
    raise KeyError(name)
