"""Where the robot may be: the state space and the validity checker.

The robot is a disc, so instead of testing a disc against the obstacles we test
its centre against the obstacles grown by its radius (the configuration-space
obstacles, grown as :mod:`semplan.world.clearance` says, the model the map
checks share).  Every test takes arrays of points or segments and answers with a
boolean array, because the roadmap asks tens of thousands of them at once.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon

from semplan.world.clearance import inflate
from semplan.world.model import Floorplan

__all__ = ["Corners", "Segments", "StateSpace", "ValidityChecker", "convex_corners", "inflate"]


@dataclass(frozen=True)
class StateSpace:
    """The axis-aligned box of the map; the robot's centre stays inside it."""

    xmin: float
    ymin: float
    xmax: float
    ymax: float

    @classmethod
    def of(cls, floorplan: Floorplan) -> StateSpace:
        """The box around every region and obstacle of the map."""
        shapes = [r.polygon for r in floorplan.regions] + [o.polygon for o in floorplan.obstacles]
        if not shapes:
            raise ValueError(f"{floorplan.path}: a floorplan without regions or obstacles has no extent")
        xmin, ymin, xmax, ymax = shapely.total_bounds(shapes)
        return cls(float(xmin), float(ymin), float(xmax), float(ymax))

    @property
    def low(self) -> np.ndarray:
        return np.array([self.xmin, self.ymin])

    @property
    def extent(self) -> np.ndarray:
        return np.array([self.xmax - self.xmin, self.ymax - self.ymin])

    @property
    def polygon(self) -> Polygon:
        return shapely.box(self.xmin, self.ymin, self.xmax, self.ymax)

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Which of the ``(N, 2)`` points lie in the box (boundary included)."""
        x, y = points[:, 0], points[:, 1]
        return (x >= self.xmin) & (x <= self.xmax) & (y >= self.ymin) & (y <= self.ymax)


class ValidityChecker:
    """Collision tests for the robot's centre against the grown obstacles of one floorplan.

    Door openings are kept apart from the obstacles: whether a door blocks is a
    property of the query, so the checker only reports which openings a segment
    crosses and leaves the decision to the caller.
    """

    def __init__(self, floorplan: Floorplan):
        self.space = StateSpace.of(floorplan)
        self.radius = floorplan.robot.radius
        self.obstacles = inflate([o.polygon for o in floorplan.obstacles], self.radius)
        shapely.prepare(self.obstacles)
        self.door_names: tuple[str, ...] = tuple(d.name for d in floorplan.doors)
        self.door_openings = np.array([d.opening for d in floorplan.doors], dtype=object)
        shapely.prepare(self.door_openings)

    def points_valid(self, points: np.ndarray) -> np.ndarray:
        """Which of the ``(N, 2)`` points are free: in the box and outside every grown obstacle."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        inside = self.space.contains(points)
        inside[inside] = ~shapely.intersects_xy(self.obstacles, points[inside, 0], points[inside, 1])
        return inside

    def segments_valid(self, segments: Segments) -> np.ndarray:
        """Which segments stay in free space over their whole length.

        The box is convex, so a segment is inside it when its two ends are.
        """
        inside = self.space.contains(segments.starts) & self.space.contains(segments.ends)
        return inside & ~shapely.intersects(self.obstacles, segments.lines)

    def door_crossings(self, segments: Segments, doors: Sequence[int] | None = None) -> np.ndarray:
        """A ``(N, len(doors))`` boolean matrix: does segment ``i`` touch the opening of the ``d``-th door.

        ``doors`` indexes ``door_names``; None means every door.
        """
        doors = range(len(self.door_names)) if doors is None else doors
        crossings = np.zeros((len(segments), len(doors)), dtype=bool)
        if len(segments):
            for column, d in enumerate(doors):
                crossings[:, column] = shapely.intersects(self.door_openings[d], segments.lines)
        return crossings


class Segments:
    """A batch of segments ``starts[i] -> ends[i]``; their shapely lines are made once, when first asked for."""

    def __init__(self, starts: np.ndarray, ends: np.ndarray, lines: np.ndarray | None = None):
        self.starts, self.ends = np.broadcast_arrays(
            np.asarray(starts, dtype=float).reshape(-1, 2), np.asarray(ends, dtype=float).reshape(-1, 2)
        )
        self._lines = lines

    def __len__(self) -> int:
        return len(self.starts)

    def __getitem__(self, selection) -> Segments:
        lines = None if self._lines is None else self._lines[selection]
        return Segments(self.starts[selection], self.ends[selection], lines)

    @property
    def lines(self) -> np.ndarray:
        if self._lines is None:
            self._lines = shapely.linestrings(np.stack([self.starts, self.ends], axis=1))
        return self._lines


#: how many corner pairs :meth:`Corners.tangent_pairs` tests at once (bounds its memory: about 25 MB)
TANGENT_BLOCK_PAIRS = 250_000


@dataclass(frozen=True)
class Corners:
    """Convex corners of obstacle rings with their two ring neighbours (``(C, 2)`` arrays each).

    Shortest paths among polygons bend only at convex corners, and only along
    lines that touch the obstacle there without entering it (tangents); the
    neighbours are what the tangent test needs.
    """

    vertices: np.ndarray
    before: np.ndarray
    after: np.ndarray

    def subset(self, keep: np.ndarray) -> Corners:
        return Corners(self.vertices[keep], self.before[keep], self.after[keep])

    def nudged(self, distance: float) -> np.ndarray:
        """Each corner moved ``distance`` out of its obstacle along the bisector of its two edges."""
        incoming = _unit(self.vertices - self.before)
        outgoing = _unit(self.after - self.vertices)
        # with the obstacle on the left, the right-hand normal points into free space
        outward = np.column_stack([incoming[:, 1] + outgoing[:, 1], -incoming[:, 0] - outgoing[:, 0]])
        return self.vertices + distance * _unit(outward)

    def tangent_pairs(self, block: int = TANGENT_BLOCK_PAIRS) -> tuple[np.ndarray, np.ndarray]:
        """Index pairs ``i < j`` whose joining line is tangent to the obstacles at both corners (by ``i``, then ``j``).

        The pairs are tested some rows ``i`` at a time, at most ``block``
        pairs: all C (C - 1) / 2 at once took some 90 bytes a pair (a
        225-room building has 8,064 corners, 32 million pairs: 2.8 GB), of
        which only the tangent ones, a few hundred thousand, are kept.
        """
        count = len(self.vertices)
        rows_per_block = max(1, block // max(count, 1))
        found = [(np.empty(0, dtype=np.int64), np.empty(0, dtype=np.int64))]
        for first in range(0, max(count - 1, 0), rows_per_block):
            rows = np.arange(first, min(first + rows_per_block, count - 1))
            widths = count - 1 - rows  # row i pairs with i + 1 .. count - 1
            a = np.repeat(rows, widths)
            b = a + 1 + np.arange(len(a)) - np.repeat(np.cumsum(widths) - widths, widths)
            keep = self._tangent_at(a, b) & self._tangent_at(b, a)
            found.append((a[keep], b[keep]))
        return np.concatenate([a for a, _ in found]), np.concatenate([b for _, b in found])

    def tangent_towards(self, point: np.ndarray) -> np.ndarray:
        """Which corners the line to ``point`` is tangent at."""
        return self._tangent_at(np.arange(len(self.vertices)), np.asarray(point, dtype=float))

    def _tangent_at(self, at: np.ndarray, towards: np.ndarray) -> np.ndarray:
        """Whether the line from corner ``at`` to ``towards`` (corner indices or a point) leaves
        both ring neighbours of ``at`` on one side."""
        target = self.vertices[towards] if towards.dtype.kind in "iu" else towards
        direction = target - self.vertices[at]
        side_before = _cross(direction, self.before[at] - self.vertices[at])
        side_after = _cross(direction, self.after[at] - self.vertices[at])
        return side_before * side_after >= 0


def convex_corners(obstacles: shapely.Geometry) -> Corners:
    """The convex corners of every ring of ``obstacles`` (a polygon or multipolygon)."""
    found = [Corners(np.empty((0, 2)), np.empty((0, 2)), np.empty((0, 2)))]
    for polygon in shapely.get_parts(obstacles):
        # exterior counter-clockwise, holes clockwise: the obstacle is always on the left
        polygon = shapely.orient_polygons(polygon)
        for ring in (polygon.exterior, *polygon.interiors):
            vertices = np.asarray(ring.coords)[:-1]
            before, after = np.roll(vertices, 1, axis=0), np.roll(vertices, -1, axis=0)
            convex = _cross(vertices - before, after - vertices) > 0
            found.append(Corners(vertices[convex], before[convex], after[convex]))
    return Corners(*(np.concatenate([getattr(c, part) for c in found]) for part in ("vertices", "before", "after")))


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]


def _unit(vectors: np.ndarray) -> np.ndarray:
    norms = np.linalg.norm(vectors, axis=1, keepdims=True)
    return vectors / np.where(norms > 0, norms, 1.0)
