"""What an action primitive works with during one step: the world, the planner, the clock.

Time only passes here: following a path at the robot's speed, or spending the
time an action takes. Either way the scenario's events are checked as time
and the robot's pose change, so a person can close a door behind the robot
while it drives on.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from shapely.geometry import LineString, Point

from semplan.execution.scenario import ScenarioRuntime
from semplan.execution.world import SimWorld
from semplan.motion.path import Path, Planner
from semplan.motion.regions import PASS_CLEARANCE, MoveGeometry

#: the robot advances this far (metres) between two checks of doors, regions and events
FOLLOW_STEP = 0.05


@dataclass
class FollowResult:
    reached: bool
    #: the closed door that stopped the robot, if one did
    blocked_by: str | None = None
    #: the region where the synchronisation policy cut the move short, and why
    interrupted_in: str | None = None
    reason: str = ""


@dataclass
class ActionContext:
    world: SimWorld
    planner: Planner
    runtime: ScenarioRuntime
    step: int
    #: stop a move as soon as the robot's region changes (the on-region-change policy)
    interrupt_on_region_change: bool = False
    #: stop a move once the clock reaches this time (the periodic policy)
    interrupt_at: float | None = None
    #: the regions the controller chose for this step besides the robot's own and the move's target
    #: (where it believed the robot was); a move plans inside these only
    allowed: frozenset[str] = frozenset()
    #: where moves aim and doors are worked from; the executor builds it once per run
    geometry: MoveGeometry | None = None
    #: everything that happened during the step, for the trace
    path: list[tuple[float, float]] = field(default_factory=list)
    #: the clock at each point of ``path`` (a point repeats while the robot stands still)
    times: list[float] = field(default_factory=list)
    regions_crossed: list[str] = field(default_factory=list)
    #: the index in ``path`` where each region of ``regions_crossed`` was entered
    crossed_at: list[int] = field(default_factory=list)
    events: list[str] = field(default_factory=list)
    _crossing: set[str] = field(default_factory=set)
    _last_region: str | None = None

    def __post_init__(self) -> None:
        if self.geometry is None:
            self.geometry = MoveGeometry(self.world.floorplan, PASS_CLEARANCE)
        self._mark()
        self._last_region = self.world.region

    def wait(self, seconds: float) -> None:
        """Let time pass while the robot stands still (an action being carried out)."""
        end = self.world.time + seconds
        while True:
            upcoming = self.runtime.next_time_event()
            if upcoming is None or upcoming > end:
                break
            self.world.time = max(self.world.time, upcoming)
            self.events.extend(self.runtime.fire(self.world, self.step))
        self.world.time = end
        self._mark()
        self.events.extend(self.runtime.fire(self.world, self.step))

    def _mark(self) -> None:
        self.path.append(self.world.pose)
        self.times.append(self.world.time)

    def follow(self, route: Path, target: str | None = None, interruptible: bool = True) -> FollowResult:
        """Drive along ``route`` at the robot's speed; stop with its front short of a closed door in the way.

        ``interruptible=False`` for the drive that is part of an action (to within reach of a door):
        actions are atomic, the synchronisation policy does not cut them short.

        The points the robot stops at, their regions and the doors close enough
        to the route to matter are found before it sets off (a region or a
        door's place does not change during a drive; whether a door is open
        does, so that is looked at on the way).
        """
        world = self.world
        speed, radius = world.floorplan.robot.speed, world.floorplan.robot.radius
        stations = follow_stations(route.length)
        if not stations:  # already there
            return FollowResult(True)
        points = [route.point_at(s) for s in stations]
        regions = world.floorplan.abstraction_of_points(points)
        near = doors_near(world.floorplan.doors, [world.pose, *points], radius + FOLLOW_STEP)
        s = 0.0
        for s_next, there, region in zip(stations, points, regions):
            here = world.pose
            if near:
                segment = LineString([here, there])
                ahead = LineString([here, route.point_at(s_next + radius)])
                for door in near:
                    if not world.open_state[door.name] and door.opening.intersects(ahead):
                        return FollowResult(False, blocked_by=door.name)
                    if door.opening.intersects(segment):
                        self._crossing.add(door.name)
            world.pose = there
            world.time += (s_next - s) / speed
            s = s_next
            self._mark()
            self._note_doors_passed()
            entered, left = self._note_region_change(region)
            self.events.extend(self.runtime.fire(world, self.step, entered, left))
            if not interruptible:
                continue
            if entered is not None and self.interrupt_on_region_change and entered != target:
                return FollowResult(False, interrupted_in=entered, reason=f"stopped on entering {entered}")
            if self.interrupt_at is not None and world.time >= self.interrupt_at - 1e-9 and s < route.length - 1e-12:
                return FollowResult(False, interrupted_in=world.region, reason=f"stopped at t={world.time:.1f}s to sample")
        return FollowResult(True)

    def _note_doors_passed(self) -> None:
        if not self._crossing:
            return
        radius = self.world.floorplan.robot.radius
        pose = Point(self.world.pose)
        for door in self.world.floorplan.doors:
            if door.name in self._crossing and door.opening.distance(pose) > radius + PASS_CLEARANCE:
                self._crossing.discard(door.name)
                self.runtime.passed.add(door.name)

    def _note_region_change(self, region: str | None) -> tuple[str | None, str | None]:
        """(entered, left) when A(pose), ``region``, changed; points outside every region (a wall gap) change nothing."""
        if region is None or region == self._last_region:
            return None, None
        left, self._last_region = self._last_region, region
        self.regions_crossed.append(region)
        self.crossed_at.append(len(self.path) - 1)
        return region, left


def follow_stations(length: float) -> list[float]:
    """The arc lengths a drive of ``length`` stops at to look around: every FOLLOW_STEP, and the end."""
    stations, s = [], 0.0
    while s < length - 1e-12:
        s = min(s + FOLLOW_STEP, length)
        stations.append(s)
    return stations


def doors_near(doors, points: list[tuple[float, float]], reach: float) -> list:
    """The doors (in map order) whose opening comes within ``reach`` of the polyline through ``points`` (two or more).

    The segments a drive tests against a door join two points of the route at
    most ``reach`` apart along it, so a door farther than that from the route
    can neither block the drive nor be crossed.
    """
    line = LineString(points)
    return [d for d in doors if d.opening.distance(line) <= reach + 1e-9]
