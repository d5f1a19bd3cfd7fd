"""Nearest neighbours and shortest routes for the roadmaps, on numpy, shapely and the standard library.

These were scipy's ``cKDTree`` and ``csgraph.dijkstra``; scipy alone is as
large as the rest of the core together (about 140 MB installed), so the core
does without it.  Neighbours come from shapely's R-tree (``dwithin`` queries,
widened until each point has ``k``), and shortest routes from A* on
adjacency lists with ``heapq`` (bench/prm.py has the timings).
"""

from __future__ import annotations

import heapq
import math
from array import array

import numpy as np
import shapely


def k_nearest(points: np.ndarray, k: int) -> np.ndarray:
    """``(N, min(k, N))`` indices of the ``k`` nearest points of each point (itself included), nearest first.

    Each round asks the R-tree for every point within a radius; a point with
    ``k`` or more within it has its ``k`` nearest among them, and the points
    with fewer try again with twice the radius.
    """
    n = len(points)
    k = min(k, n)
    nearest = np.empty((n, k), dtype=np.int64)
    if k == 0:
        return nearest
    geometries = shapely.points(points)
    tree = shapely.STRtree(geometries)
    extent = np.ptp(points, axis=0)
    # the radius of a disc holding about 1.5 k points, were the points spread evenly over their box
    radius = math.sqrt(1.5 * k * float(np.prod(extent)) / (math.pi * n)) or float(extent.max()) or 1.0
    pending = np.arange(n)
    while len(pending):
        which, other = tree.query(geometries[pending], predicate="dwithin", distance=radius)
        distance = np.linalg.norm(points[pending[which]] - points[other], axis=1)
        # by point, then by distance (at most the radius, so it moves a key by at most a half)
        other = other[np.argsort(which + distance / (2.0 * radius), kind="stable")]
        counts = np.bincount(which, minlength=len(pending))
        enough = counts >= k
        firsts = np.concatenate([[0], np.cumsum(counts)[:-1]])
        nearest[pending[enough]] = other[firsts[enough, None] + np.arange(k)]
        pending, radius = pending[~enough], 2.0 * radius
    return nearest


def by_distance(points: np.ndarray, point: np.ndarray) -> np.ndarray:
    """The indices of ``points`` from the nearest to ``point`` to the farthest (ties to the lower index)."""
    return np.argsort(np.linalg.norm(points - point, axis=1), kind="stable")


class RouteGraph:
    """Straight edges between points, as adjacency lists: the shortest route between two points off the
    graph that enter and leave it at given nodes, by A* in plain Python."""

    def __init__(self, points: np.ndarray, a: np.ndarray, b: np.ndarray, lengths: np.ndarray):
        """``points[i]`` is node ``i``; edge ``e`` joins ``a[e]`` and ``b[e]`` and is ``lengths[e]`` long."""
        self.points = points
        tails, heads = np.concatenate([a, b]), np.concatenate([b, a])
        order = np.argsort(tails, kind="stable")
        # where each node's edges begin, as machine integers: a roadmap cut down to two regions keeps one graph
        # over every node of the map, and a list of them cost 36 bytes a node (10,000 nodes: 360 KB a graph)
        first = np.concatenate([[0], np.cumsum(np.bincount(tails, minlength=len(points)))]).astype(np.int64)
        self._first = array("q", first.tobytes())
        self._heads = heads[order].tolist()
        self._lengths = np.concatenate([lengths, lengths])[order].tolist()

    def route(self, start: np.ndarray, entries: np.ndarray, goal: np.ndarray, exits: np.ndarray) -> list[int] | None:
        """The nodes of the shortest route from ``start`` into the graph at a node of ``entries``, along its
        edges, and out at a node of ``exits`` to ``goal``; None when no entry reaches an exit.

        The straight line to the goal is the estimate that guides the search:
        no route is shorter, so a route found is the shortest once every
        route still open is estimated at least as long.
        """
        n = len(self.points)
        estimate = np.linalg.norm(self.points - goal, axis=1).tolist()
        leave = dict(zip(exits.tolist(), (estimate[node] for node in exits.tolist())))
        reached, previous, settled = [math.inf] * n, [-1] * n, bytearray(n)
        heap = []
        for node, cost in zip(entries.tolist(), np.linalg.norm(self.points[entries] - start, axis=1).tolist()):
            if cost < reached[node]:
                reached[node] = cost
                heap.append((cost + estimate[node], node))
        heapq.heapify(heap)
        best, best_exit = math.inf, -1
        first, heads, lengths = self._first, self._heads, self._lengths
        while heap:
            bound, node = heapq.heappop(heap)
            if bound >= best:
                break
            if settled[node]:
                continue
            settled[node] = 1
            here = reached[node]
            if node in leave and here + leave[node] < best:
                best, best_exit = here + leave[node], node
            for edge in range(first[node], first[node + 1]):
                head, through = heads[edge], here + lengths[edge]
                if through < reached[head]:
                    reached[head], previous[head] = through, node
                    heapq.heappush(heap, (through + estimate[head], head))
        if best_exit < 0:
            return None
        order = [best_exit]
        while previous[order[-1]] >= 0:
            order.append(previous[order[-1]])
        return order[::-1]
