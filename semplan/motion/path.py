"""A solution path: a polyline the robot follows at a set speed."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np


@dataclass(frozen=True, eq=False)
class Path:
    """Waypoints ``points`` (``N x 2``, ``N >= 1``) joined by straight segments.

    Paths compare by identity: equal-looking float arrays are rarely what a
    caller means to compare, and numpy arrays have no single truth value.
    """

    points: np.ndarray
    #: arc length at each waypoint, ``cumulative[0] == 0``
    cumulative: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        points = np.array(self.points, dtype=float).reshape(-1, 2)
        if len(points) == 0:
            raise ValueError("a path needs at least one point")
        points.setflags(write=False)
        steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
        cumulative = np.concatenate([[0.0], np.cumsum(steps)])
        cumulative.setflags(write=False)
        object.__setattr__(self, "points", points)
        object.__setattr__(self, "cumulative", cumulative)

    @property
    def length(self) -> float:
        return float(self.cumulative[-1])

    @property
    def start(self) -> tuple[float, float]:
        return (float(self.points[0, 0]), float(self.points[0, 1]))

    @property
    def end(self) -> tuple[float, float]:
        return (float(self.points[-1, 0]), float(self.points[-1, 1]))

    def point_at(self, s: float) -> tuple[float, float]:
        """The point after travelling ``s`` along the path, clamped to its two ends."""
        if s <= 0.0:
            return self.start
        if s >= self.length:
            return self.end
        i = int(np.searchsorted(self.cumulative, s, side="right")) - 1
        t = (s - self.cumulative[i]) / (self.cumulative[i + 1] - self.cumulative[i])
        x, y = self.points[i] + t * (self.points[i + 1] - self.points[i])
        return (float(x), float(y))

    def to_json(self) -> dict:
        return {"points": self.points.tolist(), "length": self.length}


class Planner(Protocol):
    """What plans the robot's paths, for the simulated house's moves and the travel costs (semplan.motion.Roadmap
    implements it)."""

    def plan(self, start, goal, closed_doors: frozenset[str] = frozenset()) -> Path | None: ...

    def plan_to_region(self, start, region: str, closed_doors: frozenset[str] = frozenset()) -> Path | None: ...

    def within(self, regions: Iterable[str]) -> Planner:
        """The same planner, restricted to the points the abstraction maps into ``regions``."""
        ...
