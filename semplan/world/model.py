"""The typed floorplan: what the loader produces and every later stage reads.

Regions may nest (the fridge area inside the kitchen). The abstraction function
maps a point to the smallest-area region containing it, so a point in the fridge
area is "fridge", not "kitchen"; adjacency is derived from geometry.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from shapely.geometry import LineString, Polygon

from semplan.errors import SourceSpan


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

    def region(self, name: str) -> Region:
        for r in self.regions:
            if r.name == name:
                return r
        raise KeyError(name)

    @property
    def region_names(self) -> tuple[str, ...]:
        return tuple(r.name for r in self.regions)

    @property
    def openables(self) -> tuple[str, ...]:
        """Names of everything that opens and closes: doors and containers."""
        return tuple(d.name for d in self.doors) + tuple(c.name for c in self.containers)
