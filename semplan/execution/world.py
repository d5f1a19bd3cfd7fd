"""The simulated world: doors, containers, objects, the robot's pose and a person.

The world is the ground truth the controller only sees through its sensors.
Sensors come from two sources (docs/architecture.md): the world computes
``<name>_open`` (role ``openable``), ``has_<object>`` and ``person_in_<region>``
itself; every other input is scripted by the scenario and keeps the value it
was last set to.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from semplan.logic.expr import Value
from semplan.logic.gr1 import BoolDomain, EnumDomain, GR1Spec, IntDomain, Variable
from semplan.world.model import Floorplan

#: where an object is when the robot carries it
HELD = "robot"


@dataclass
class SimWorld:
    floorplan: Floorplan
    #: door and container name -> open?
    open_state: dict[str, bool]
    #: object name -> region, container or HELD
    object_place: dict[str, str]
    pose: tuple[float, float]
    #: the region the scripted person stands in, or None when nobody is home
    person: str | None = None
    #: values of the sensors the scenario scripts
    scripted: dict[str, Value] = field(default_factory=dict)
    time: float = 0.0
    #: where a loose object lies, when that is known (the map's point, or where the robot put it down)
    object_points: dict[str, tuple[float, float]] = field(default_factory=dict)
    #: (time, name, open?) for every door or container that changed, in order
    openings: list[tuple[float, str, bool]] = field(default_factory=list)
    #: (time, object, new place) for every object that moved, in order
    object_moves: list[tuple[float, str, str]] = field(default_factory=list)
    #: (time, region) for every move of the person
    person_moves: list[tuple[float, str]] = field(default_factory=list)

    @classmethod
    def initial(cls, floorplan: Floorplan, person: str | None = None) -> "SimWorld":
        """The world as the map describes it: doors and containers in their initial state."""
        open_state = {d.name: d.initially_open for d in floorplan.doors}
        open_state.update({c.name: c.initially_open for c in floorplan.containers})
        places = {o.name: o.location for o in floorplan.objects}
        for container in floorplan.containers:
            for held in container.holds:
                places.setdefault(held, container.name)
        points = {o.name: tuple(o.position) for o in floorplan.objects if o.position is not None}
        return cls(floorplan, open_state, places, tuple(floorplan.robot.start), person, object_points=points)

    def set_open(self, name: str, is_open: bool) -> None:
        if self.open_state[name] != is_open:
            self.open_state[name] = is_open
            self.openings.append((self.time, name, is_open))

    def place_object(self, name: str, place: str, point: tuple[float, float] | None = None) -> None:
        """Move an object to a region, a container or the robot; ``point`` is where it lies, if known."""
        self.object_place[name] = place
        self.object_points.pop(name, None)
        if point is not None:
            self.object_points[name] = point
        self.object_moves.append((self.time, name, place))

    def move_person(self, region: str) -> None:
        self.person = region
        self.person_moves.append((self.time, region))

    # -- queries -----------------------------------------------------------

    @property
    def region(self) -> str | None:
        """A(x, y) of the robot's pose."""
        return self.floorplan.abstraction(*self.pose)

    @property
    def closed_doors(self) -> frozenset[str]:
        return frozenset(d.name for d in self.floorplan.doors if not self.open_state[d.name])

    def container_region(self, name: str) -> str | None:
        for c in self.floorplan.containers:
            if c.name == name:
                return c.region
        return None

    def reachable(self, name: str) -> bool:
        """The robot can take the object: it lies in the robot's region, loose or in an open container."""
        place = self.object_place.get(name)
        if place is None or place == HELD:
            return False
        container_region = self.container_region(place)
        if container_region is not None:
            return container_region == self.region and self.open_state[place]
        return place == self.region

    def lies_in(self, obj: str, place: str) -> bool:
        """The object is in the container ``place``, or somewhere in the region ``place`` (nested areas included)."""
        where = self.object_place.get(obj)
        if where is None or where == HELD:
            return False
        return where == place or self.within(self.container_region(where) or where, place)

    def within(self, region: str | None, place: str) -> bool:
        """``region`` is ``place`` or an area nested in it, at any depth."""
        names = self.floorplan.region_names
        while region is not None and region != place:
            region = self.floorplan.region(region).parent if region in names else None
        return region == place

    # -- sensors -----------------------------------------------------------

    def sense(self, spec: GR1Spec) -> dict[str, Value]:
        """The value of every environment variable of the spec, as the world reports it now."""
        return {v.name: self.sensor_value(v) for v in spec.inputs}

    def sensor_value(self, variable: Variable) -> Value:
        computed = self.computed_sensor(variable)
        if computed is not None:
            return computed
        if variable.name in self.scripted:
            return self.scripted[variable.name]
        return default_value(variable)

    def computed_sensor(self, variable: Variable) -> bool | None:
        """The value the world computes for this input, or None when the scenario scripts it."""
        if variable.role == "openable" and variable.target in self.open_state:
            return self.open_state[variable.target]
        if variable.role == "placement":
            obj, place = variable.target.split(" in ")
            return self.lies_in(obj, place)
        if variable.role != "sensor":
            return None
        name = variable.name
        if name.startswith("has_") and name[4:] in self.object_place:
            return self.object_place[name[4:]] == HELD
        if name.startswith("person_in_") and name[10:] in self.floorplan.region_names:
            return self.person == name[10:]
        return None

    def snapshot(self) -> dict:
        """The state of the world as plain data (for traces and pictures)."""
        return {
            "time": round(self.time, 3),
            "pose": [round(self.pose[0], 4), round(self.pose[1], 4)],
            "region": self.region,
            "open": dict(self.open_state),
            "objects": dict(self.object_place),
            "person": self.person,
            "scripted": dict(self.scripted),
        }


def default_value(variable: Variable) -> Value:
    """What an unscripted input reads: false, the first enumeration value, the lowest integer."""
    if isinstance(variable.domain, EnumDomain):
        return variable.domain.values[0]
    if isinstance(variable.domain, IntDomain):
        return variable.domain.low
    assert isinstance(variable.domain, BoolDomain)
    return False

