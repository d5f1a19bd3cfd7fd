"""What the robot's steps cost on the floorplan, for choosing which goal to serve next (semplan.synthesis.scheduler).

The goal scheduler plays the controller's moves out ahead; each move from one
region into the next is priced as the ``move`` primitive would drive it: the
shortest roadmap path from where the robot stands to the arrival points of the
target region, inside the two regions, every door open (the look-ahead's world
opens what the robot opens), ending where that path ends (from a free point of the region when the robot
stands elsewhere, as before the simulated house places it). A step costs a
little besides, so that of two equally long ways the one with fewer steps is
taken.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from semplan.logic.expr import Value
from semplan.motion.path import Planner
from semplan.motion.regions import PASS_CLEARANCE, MoveGeometry
from semplan.world.model import Floorplan

Pose = tuple[float, float]

#: metres one controller step costs besides its travel (ties between equally long ways go to fewer steps)
STEP_METRES = 0.01
#: the price of a move the roadmap finds no path for (the look-ahead then avoids it)
NO_PATH_METRES = 1e6


class TravelCost:
    """The scheduler's travel model: where the robot is now, and what a step from one state to the next costs."""

    def __init__(self, floorplan: Floorplan, planner: Planner, location: str, geometry: MoveGeometry | None = None):
        self.planner = planner
        self.location = location
        #: the robot's pose now: the runtime's robot, told when a run begins (``GoalScheduler.attach``)
        self.pose: Callable[[], Pose] | None = None
        #: the simulated house's, when there is one: its arrival spaces are then derived once for both
        self.geometry = geometry or MoveGeometry(floorplan, PASS_CLEARANCE)
        self._moves: dict[tuple, tuple[float, Pose]] = {}

    def start(self) -> Pose:
        if self.pose is None:
            raise RuntimeError("TravelCost.start before a run gave it the robot's pose (GoalScheduler.attach)")
        x, y = self.pose()
        return (round(float(x), 3), round(float(y), 3))

    def step(self, pose: Pose, before: Mapping[str, Value], after: Mapping[str, Value]) -> tuple[float, Pose]:
        """Metres and the pose after the step from ``before`` to ``after`` (their ``location`` values), from ``pose``."""
        a, b = before.get(self.location), after.get(self.location)
        if a == b or a is None or b is None:
            return STEP_METRES, pose
        key = (pose, a, b)
        if key not in self._moves:
            a, b = str(a), str(b)
            if self.geometry.floorplan.abstraction(*pose) != a:  # where the controller will have put it (a placement)
                pose = self.anchor(a)
            route = self.geometry.way_in(self.planner.within({a, b}), pose, a, b)
            if route is None:  # priced out, and the look-ahead goes on from the target
                self._moves[key] = (NO_PATH_METRES, self.anchor(b))
            else:
                x, y = route.points[-1]
                self._moves[key] = (STEP_METRES + route.length, (round(float(x), 3), round(float(y), 3)))
        return self._moves[key]

    def anchor(self, region: str) -> Pose:
        """A free point of ``region`` where moves arrive: where a look-ahead puts a robot it cannot place better."""
        point = self.geometry.arrival_space(region).representative_point()
        return (round(float(point.x), 3), round(float(point.y), 3))
