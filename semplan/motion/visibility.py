"""The exact shortest path among the grown obstacles, by a visibility graph.

This is the yardstick for the roadmap, used by the tests and ``bench/prm.py``,
not by the simulator: it is exact but slow to build on large maps.  It shares
only the obstacle model (:func:`~semplan.motion.space.inflate`) with the
roadmap; its collision test is its own (a segment may touch an obstacle's
boundary but not enter its interior), so the two check each other.

Shortest paths among polygons bend only at convex obstacle corners and only
along lines tangent there, so the graph keeps just those vertex pairs.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import shapely

from semplan.motion.graph import RouteGraph
from semplan.motion.path import Path
from semplan.motion.space import StateSpace, convex_corners, inflate
from semplan.world.model import Floorplan

#: DE-9IM pattern: the interiors of the two geometries meet
_INTERIORS_MEET = "T********"


class VisibilityGraph:
    """Exact shortest paths for a disc robot on one floorplan."""

    def __init__(self, floorplan: Floorplan, exact_disc_bound: bool = False):
        """``exact_disc_bound``: grow the obstacles by fine polygons inside the exact disc sum, so the
        path is no longer than the true disc robot's shortest path (a lower bound for benchmarks)."""
        self.space = StateSpace.of(floorplan)
        polygons = [o.polygon for o in floorplan.obstacles]
        radius = floorplan.robot.radius
        self.obstacles = inflate(polygons, radius, quad_segs=64, outside=False) if exact_disc_bound else inflate(polygons, radius)
        self.doors = {d.name: d.opening for d in floorplan.doors}
        corners = convex_corners(self.obstacles)
        self._corners = corners.subset(self.space.contains(corners.vertices))
        self.vertices = self._corners.vertices
        self._graphs: dict[frozenset[str], RouteGraph] = {}

    def shortest_path(self, start, goal, closed_doors: Iterable[str] = frozenset()) -> Path | None:
        """The shortest path from ``start`` to ``goal`` avoiding ``closed_doors``, or None."""
        closed = frozenset(set(closed_doors) & self.doors.keys())
        start, goal = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
        ends = np.stack([start, goal])
        if not self._points_free(ends).all():
            return None
        if self._segments_free(start[None], goal[None], closed)[0]:
            return Path(ends)
        entries, exits = (self._seen_from(end, closed) for end in (start, goal))
        order = self._vertex_graph(closed).route(start, entries, goal, exits)
        if order is None:
            return None
        return Path(np.concatenate([start[None], self.vertices[order], goal[None]]))

    def _seen_from(self, point: np.ndarray, closed: frozenset[str]) -> np.ndarray:
        """The corners the straight segment from ``point`` reaches."""
        n = len(self.vertices)
        return np.flatnonzero(self._segments_free(np.broadcast_to(point, (n, 2)), self.vertices, closed))

    def _points_free(self, points: np.ndarray) -> np.ndarray:
        inside = self.space.contains(points)
        return inside & ~shapely.intersects_xy(self.obstacles, points[:, 0], points[:, 1])

    def _segments_free(self, starts: np.ndarray, ends: np.ndarray, closed: frozenset[str]) -> np.ndarray:
        """Segments whose ends are in the box and that neither enter an obstacle nor touch a closed door."""
        free = self.space.contains(starts) & self.space.contains(ends)
        lines = shapely.linestrings(np.stack([starts, ends], axis=1))
        free &= ~shapely.relate_pattern(self.obstacles, lines, _INTERIORS_MEET)
        for name in sorted(closed):
            free &= ~shapely.intersects(self.doors[name], lines)
        return free

    def _vertex_graph(self, closed: frozenset[str]) -> RouteGraph:
        """The edges between corners that see each other along a common tangent."""
        if closed not in self._graphs:
            a, b = self._corners.tangent_pairs()
            free = self._segments_free(self.vertices[a], self.vertices[b], closed)
            a, b = a[free], b[free]
            lengths = np.linalg.norm(self.vertices[a] - self.vertices[b], axis=1)
            self._graphs[closed] = RouteGraph(self.vertices, a, b, lengths)
        return self._graphs[closed]
