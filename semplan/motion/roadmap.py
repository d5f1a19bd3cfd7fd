"""The probabilistic roadmap: built once per map, queried for every move.

Nodes are quasi-random Halton samples of the free space plus the convex
corners of the grown obstacles; each node is joined to its k nearest
neighbours, and each corner to the corners it shares a tangent with, where
the straight segment is free.  A query links the start and the goal into the
roadmap, runs Dijkstra on the edges that cross no closed door, and shortcuts
the result.  Doors are decided per query, not at build time, because the
controller opens and closes them while the robot moves.

The corner edges are what lets shortcutting reach the true shortest path:
nearest-neighbour edges alone zig-zag, and a shortcut can only drop
waypoints, never add the corner a zig-zag went past.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
import numpy as np

from semplan.motion.graph import RouteGraph, by_distance, k_nearest
from semplan.motion.halton import ScrambledHalton
from semplan.motion.path import Path
from semplan.motion.regions import CorridorChecker, RegionCorridor
from semplan.motion.reasons import NoPath, explain
from semplan.motion.space import Corners, Segments, ValidityChecker, convex_corners
from semplan.world.model import Floorplan

Point = tuple[float, float]

#: how far (in map units) a corner node sits outside its grown obstacle, so edges to it stay free
CORNER_NUDGE = 1e-4


@dataclass(frozen=True)
class ProblemDefinition:
    """One query: from ``start`` to the point ``goal`` or into the region ``goal_region``."""

    start: Point
    goal: Point | None = None
    goal_region: str | None = None
    #: names of the closed doors and containers; containers never block motion
    closed_doors: frozenset[str] = frozenset()

    def __post_init__(self) -> None:
        if (self.goal is None) == (self.goal_region is None):
            raise ValueError("a problem has exactly one of a goal point and a goal region")


class Roadmap:
    """A PRM over one floorplan; build it with :meth:`build`, then call :meth:`plan` as often as needed."""

    def __init__(
        self,
        floorplan: Floorplan,
        checker: ValidityChecker,
        nodes: np.ndarray,
        corners: Corners,
        edges: np.ndarray,
        edge_doors: np.ndarray,
        k: int,
    ):
        self.floorplan = floorplan
        self.checker = checker
        #: ``(N, 2)`` node positions: the obstacle corners first, then the samples
        self.nodes = nodes
        #: the exact corners behind the first ``len(corners.vertices)`` nodes
        self.corners = corners
        #: ``(E, 2)`` node index pairs ``i < j`` of the free edges
        self.edges = edges
        #: ``(E, D)`` whether edge ``e`` crosses the opening of door ``d`` (order of ``checker.door_names``)
        self.edge_doors = edge_doors
        self.edge_lengths = np.linalg.norm(self.nodes[edges[:, 1]] - self.nodes[edges[:, 0]], axis=1)
        self.k = k
        self._door_index = {name: d for d, name in enumerate(checker.door_names)}
        self._containers = frozenset(c.name for c in floorplan.containers)
        self._graphs: dict[tuple[int, ...], RouteGraph] = {}
        self._region_goals: dict[str, Point] = {}
        self._restricted: dict[frozenset[str], Roadmap] = {}

    @classmethod
    def build(cls, floorplan: Floorplan, samples: int = 2000, k: int = 12, seed: int = 0) -> Roadmap:
        """Sample ``samples`` free Halton points (scrambled with ``seed``), add the corners, connect."""
        if samples < 0 or k < 1:
            raise ValueError("a roadmap needs samples >= 0 and k >= 1")
        checker = ValidityChecker(floorplan)
        corners = convex_corners(checker.obstacles)
        corner_nodes = corners.nudged(CORNER_NUDGE)
        free = checker.points_valid(corner_nodes)
        corners, corner_nodes = corners.subset(free), corner_nodes[free]
        nodes = np.concatenate([corner_nodes, _free_halton_points(checker, samples, seed)])
        edges = _unique_pairs(*_nearest_pairs(nodes, k), *corners.tangent_pairs(), n=len(nodes))
        segments = Segments(nodes[edges[:, 0]], nodes[edges[:, 1]])
        free = checker.segments_valid(segments)
        edges, edge_doors = edges[free], checker.door_crossings(segments[free])
        return cls(floorplan, checker, nodes, corners, edges, edge_doors, k)

    def within(self, regions: Iterable[str]) -> Roadmap:
        """This roadmap cut down to the points the abstraction maps into ``regions`` (cached per set).

        A move the controller chose from A to B plans on ``within({A, B})``, so
        its path never enters a third region (semplan.motion.regions).
        """
        key = frozenset(regions)
        if key not in self._restricted:
            corridor = RegionCorridor(self.floorplan, key)
            inside = corridor.segments_inside(Segments(self.nodes[self.edges[:, 0]], self.nodes[self.edges[:, 1]]))
            self._restricted[key] = Roadmap(
                self.floorplan, CorridorChecker(self.checker, corridor), self.nodes, self.corners,
                self.edges[inside], self.edge_doors[inside], self.k,
            )
        return self._restricted[key]

    # -- queries -----------------------------------------------------------------

    def plan(self, start: Point, goal: Point, closed_doors: Iterable[str] = frozenset()) -> Path | None:
        """The smoothed collision-free path from ``start`` to ``goal``, or None when there is none."""
        return self.solve(ProblemDefinition(_point(start), goal=_point(goal), closed_doors=_names(closed_doors)))

    def plan_to_region(self, start: Point, region_name: str, closed_doors: Iterable[str] = frozenset()) -> Path | None:
        """A path from ``start`` to a free point the abstraction maps to ``region_name``."""
        return self.solve(ProblemDefinition(_point(start), goal_region=region_name, closed_doors=_names(closed_doors)))

    def solve(self, problem: ProblemDefinition) -> Path | None:
        """Answer one problem; None when the start or goal is not free or no route avoids the closed doors."""
        blocked = self._blocking_doors(problem.closed_doors)
        goal = problem.goal if problem.goal is not None else self.region_goal(problem.goal_region)
        start, goal = np.array(problem.start, dtype=float), np.array(goal, dtype=float)
        if not self.checker.points_valid(np.stack([start, goal])).all():
            return None
        if self._visible(start, goal, blocked)[0]:
            return Path(np.stack([start, goal]))
        route = self._shortest_route(start, goal, blocked)
        if route is None:
            return None
        return Path(self.shortcut(route, blocked))

    def why_no_path(self, problem: ProblemDefinition) -> NoPath:
        """Why :meth:`solve` answers None for ``problem``: a blocked end, closed doors, a gap too narrow
        (which, by how much), or a route the roadmap missed."""
        goal = problem.goal if problem.goal is not None else self.region_goal(problem.goal_region)
        samples = len(self.nodes) - len(self.corners.vertices)
        return explain(self.floorplan, self.checker.obstacles, self.checker.space.polygon, problem.start, goal,
                       problem.closed_doors, samples)

    def region_goal(self, region_name: str) -> Point:
        """The goal point used for ``region_name``: one the world marks as free inside it."""
        if region_name not in self._region_goals:
            self.floorplan.region(region_name)  # KeyError for a name the map lacks
            self._region_goals[region_name] = tuple(
                self.floorplan.free_point_in_region(region_name, self.checker.radius)
            )
        return self._region_goals[region_name]

    def shortcut(self, points: np.ndarray, blocked: tuple[int, ...] = ()) -> np.ndarray:
        """Greedy shortcutting: from each kept point jump to the farthest later point it sees.

        ``blocked`` holds indices into ``checker.door_names`` of doors a shortcut may not cross.

        Visibility between all pairs is computed in one vectorised call, and a
        second pass over the kept points could not jump further, so one pass
        is the fixpoint of the repeated procedure.
        """
        m = len(points)
        if m <= 2:
            return points
        i_idx, j_idx = np.triu_indices(m, 2)
        sees = np.eye(m, k=1, dtype=bool)
        sees[i_idx, j_idx] = self._visible(points[i_idx], points[j_idx], blocked)
        kept = [0]
        while kept[-1] != m - 1:
            kept.append(int(np.flatnonzero(sees[kept[-1]])[-1]))
        return points[kept]

    # -- internals ---------------------------------------------------------------

    def _blocking_doors(self, closed: frozenset[str]) -> tuple[int, ...]:
        unknown = sorted(closed - self._door_index.keys() - self._containers)
        if unknown:
            raise ValueError(f"not a door or container of {self.floorplan.path}: {', '.join(unknown)}")
        return tuple(sorted(self._door_index[name] for name in closed if name in self._door_index))

    def _visible(self, starts: np.ndarray, ends: np.ndarray, blocked: tuple[int, ...]) -> np.ndarray:
        """Which segments ``starts[i] -> ends[i]`` (either may be one point) are free and cross no closed door."""
        segments = Segments(starts, ends)
        free = self.checker.segments_valid(segments)
        if blocked and free.any():
            free[free] = ~self.checker.door_crossings(segments[free], blocked).any(axis=1)
        return free

    def _links(self, point: np.ndarray, blocked: tuple[int, ...]) -> np.ndarray:
        """The nodes ``point`` is joined to for a query.

        These are the ``k`` nearest nodes it sees (widening the search until
        ``k`` are seen or every node was tried) and every corner it sees along
        a tangent, so the first and last legs of a route can be straight.
        """
        n = len(self.nodes)
        if n == 0:
            return np.empty(0, dtype=int)
        wanted, order = min(self.k, n), by_distance(self.nodes, point)
        while True:
            nearest = order[:wanted]
            seen = self._visible(point, self.nodes[nearest], blocked)
            if seen.sum() >= min(self.k, n) or wanted == n:
                break
            wanted = min(4 * wanted, n)
        tangent = np.flatnonzero(self.corners.tangent_towards(point))
        tangent = tangent[self._visible(point, self.nodes[tangent], blocked)]
        return np.union1d(nearest[seen][: self.k], tangent).astype(int)

    def _open_graph(self, blocked: tuple[int, ...]) -> RouteGraph:
        """The roadmap edges crossing no door in ``blocked`` (cached per set of doors)."""
        if blocked not in self._graphs:
            usable = ~self.edge_doors[:, list(blocked)].any(axis=1) if blocked else np.ones(len(self.edges), bool)
            self._graphs[blocked] = RouteGraph(
                self.nodes, self.edges[usable, 0], self.edges[usable, 1], self.edge_lengths[usable]
            )
        return self._graphs[blocked]

    def _shortest_route(self, start: np.ndarray, goal: np.ndarray, blocked: tuple[int, ...]) -> np.ndarray | None:
        """The shortest route on the open edges from the nodes the start links to to those the goal links to."""
        order = self._open_graph(blocked).route(start, self._links(start, blocked), goal, self._links(goal, blocked))
        if order is None:
            return None
        return np.concatenate([start[None, :], self.nodes[np.array(order, dtype=int)], goal[None, :]])


def _names(closed_doors: Iterable[str]) -> frozenset[str]:
    if isinstance(closed_doors, str):
        raise TypeError(f"closed_doors takes a collection of names; got the single name {closed_doors!r}")
    return frozenset(closed_doors)


def _point(p: Point) -> Point:
    x, y = p
    return (float(x), float(y))


def _free_halton_points(checker: ValidityChecker, count: int, seed: int) -> np.ndarray:
    """The first ``count`` free points of a scrambled Halton sequence over the state space.

    The sequence is drawn in batches sized by the free fraction of the box; a
    map with (almost) no free space gives fewer points rather than looping.
    """
    space = checker.space
    box_area = float(np.prod(space.extent))
    if count == 0 or box_area <= 0:
        return np.empty((0, 2))
    free_fraction = max(1.0 - checker.obstacles.intersection(space.polygon).area / box_area, 0.01)
    sampler = ScrambledHalton(seed)
    found, have, drawn, budget = [], 0, 0, 4 * int(count / free_fraction) + 64
    while have < count and drawn < budget:
        batch = int(1.1 * (count - have) / free_fraction) + 16
        points = space.low + sampler.random(batch) * space.extent
        drawn += batch
        found.append(points[checker.points_valid(points)])
        have += len(found[-1])
    return np.concatenate(found)[:count]


def _nearest_pairs(nodes: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Pairs ``(i, j)`` where ``j`` is among the ``k`` nearest neighbours of node ``i`` (self included)."""
    neighbours = k_nearest(nodes, k + 1)
    return np.repeat(np.arange(len(nodes)), neighbours.shape[1]), neighbours.ravel()


def _unique_pairs(*ends: np.ndarray, n: int) -> np.ndarray:
    """The distinct unordered pairs ``i != j`` among ``(a1, b1, a2, b2, ...)``, as ``(E, 2)`` rows ``i < j``."""
    a = np.concatenate(ends[0::2]).astype(np.int64)
    b = np.concatenate(ends[1::2]).astype(np.int64)
    distinct = a != b
    a, b = np.minimum(a, b)[distinct], np.maximum(a, b)[distinct]
    keys = np.unique(a * n + b)
    return np.column_stack([keys // n, keys % n])
