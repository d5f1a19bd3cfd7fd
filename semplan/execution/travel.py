"""What a step costs on the floorplan, for choosing which goal to serve next (semplan.synthesis.scheduler).

The look-ahead of the goal scheduler plays the controller's moves out over
regions; a step is priced by the roadmap: the length of the shortest path
between the places the robot stands in the two regions (a free point of each
region's arrival space, where moves aim), plus a little for the step itself,
so that of two equally long ways the one with fewer steps is taken.
"""

from __future__ import annotations

from collections.abc import Mapping

from semplan.execution.context import PASS_CLEARANCE, Planner
from semplan.logic.expr import Value
from semplan.motion.regions import MoveGeometry
from semplan.world.model import Floorplan

#: metres one controller step costs besides its travel (ties between equally long ways go to fewer steps)
STEP_METRES = 0.01
#: the price of a move the roadmap finds no path for (the look-ahead then avoids it)
NO_PATH_METRES = 1e6


class TravelCost:
    """Metres of travel for a step from one controller state to the next (their ``location`` values)."""

    def __init__(self, floorplan: Floorplan, planner: Planner, location: str):
        self.planner = planner
        self.location = location
        self.geometry = MoveGeometry(floorplan, PASS_CLEARANCE)
        self._anchors: dict[str, tuple[float, float]] = {}
        self._metres: dict[tuple[str, str], float] = {}

    def __call__(self, before: Mapping[str, Value], after: Mapping[str, Value]) -> float:
        a, b = before.get(self.location), after.get(self.location)
        if a == b or a is None or b is None:
            return STEP_METRES
        return STEP_METRES + self.between(str(a), str(b))

    def between(self, a: str, b: str) -> float:
        """The roadmap's shortest path between the anchors of regions ``a`` and ``b``, doors all open."""
        key = (a, b) if a <= b else (b, a)
        if key not in self._metres:
            route = self.planner.plan(self.anchor(a), self.anchor(b))
            self._metres[key] = NO_PATH_METRES if route is None else route.length
        return self._metres[key]

    def anchor(self, region: str) -> tuple[float, float]:
        if region not in self._anchors:
            point = self.geometry.arrival_space(region).representative_point()
            self._anchors[region] = (float(point.x), float(point.y))
        return self._anchors[region]
