"""Nearest neighbours and A* routes of semplan.motion.graph, against brute force and networkx."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest

from semplan.motion.graph import RouteGraph, by_distance, k_nearest


def brute_kth_distances(points: np.ndarray, k: int) -> np.ndarray:
    distances = np.linalg.norm(points[:, None, :] - points[None, :, :], axis=2)
    return np.sort(distances, axis=1)[:, :k]


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("k", [1, 5, 13])
def test_k_nearest_are_the_nearest_by_brute_force(seed, k):
    rng = np.random.default_rng(seed)
    # a dense cluster and a few far points: the far ones need the radius widened several times
    points = np.concatenate([rng.random((300, 2)), 40.0 + 5.0 * rng.random((6, 2))])
    nearest = k_nearest(points, k)
    assert nearest.shape == (len(points), k)
    assert (nearest[:, 0] == np.arange(len(points))).all()  # itself first
    found = np.linalg.norm(points[nearest] - points[:, None, :], axis=2)
    assert np.allclose(found, brute_kth_distances(points, k))
    assert (np.diff(found, axis=1) >= 0).all()


@pytest.mark.parametrize("points", [
    np.zeros((5, 2)),                                        # one spot: no area, no extent
    np.column_stack([np.arange(8.0), np.zeros(8)]),          # on a line: no area
    np.array([[0.0, 0.0], [3.0, 4.0]]),                      # fewer points than k
    np.empty((0, 2)),
])
def test_k_nearest_on_degenerate_sets(points):
    nearest = k_nearest(points, 4)
    assert nearest.shape == (len(points), min(4, len(points)))
    for i, row in enumerate(nearest):
        assert len(set(row.tolist())) == len(row)
        found = np.linalg.norm(points[row] - points[i], axis=1)
        assert np.allclose(found, brute_kth_distances(points, len(row))[i])


def test_by_distance_orders_every_point():
    points = np.array([[5.0, 0.0], [1.0, 0.0], [3.0, 0.0], [1.0, 0.0]])
    assert by_distance(points, np.array([0.0, 0.0])).tolist() == [1, 3, 2, 0]


@pytest.mark.parametrize("seed", range(6))
def test_routes_are_as_short_as_networkx_finds(seed):
    rng = np.random.default_rng(seed)
    points = 10.0 * rng.random((60, 2))
    pairs = np.array([(i, j) for i in range(60) for j in range(i + 1, 60) if rng.random() < 0.08])
    a, b = pairs[:, 0], pairs[:, 1]
    lengths = np.linalg.norm(points[a] - points[b], axis=1)
    graph = RouteGraph(points, a, b, lengths)
    start, goal = np.array([-1.0, -1.0]), np.array([11.0, 11.0])
    entries, exits = rng.choice(60, 3, replace=False), rng.choice(60, 3, replace=False)

    reference = nx.Graph()
    reference.add_nodes_from(["start", "goal", *range(60)])
    reference.add_weighted_edges_from(zip(a.tolist(), b.tolist(), lengths.tolist()))
    reference.add_weighted_edges_from(("start", int(n), float(np.linalg.norm(points[n] - start))) for n in entries)
    reference.add_weighted_edges_from((int(n), "goal", float(np.linalg.norm(points[n] - goal))) for n in exits)
    route = graph.route(start, entries, goal, exits)
    if not nx.has_path(reference, "start", "goal"):
        assert route is None
        return
    best = nx.shortest_path_length(reference, "start", "goal", weight="weight")
    assert route[0] in entries and route[-1] in exits
    assert all(reference.has_edge(u, v) for u, v in zip(route, route[1:]))
    walked = np.concatenate([start[None], points[route], goal[None]])
    assert np.isclose(np.linalg.norm(np.diff(walked, axis=0), axis=1).sum(), best)


def test_no_route_without_entries_or_between_parts():
    points = np.array([[0.0, 0.0], [1.0, 0.0], [5.0, 0.0], [6.0, 0.0]])
    graph = RouteGraph(points, np.array([0, 2]), np.array([1, 3]), np.array([1.0, 1.0]))
    here, there = np.array([-1.0, 0.0]), np.array([7.0, 0.0])
    assert graph.route(here, np.array([0]), there, np.array([3])) is None
    assert graph.route(here, np.array([], dtype=int), there, np.array([3])) is None
    assert graph.route(here, np.array([2]), there, np.array([3])) == [2, 3]


def test_a_graph_of_few_edges_over_many_nodes_keeps_little():
    """A roadmap cut down to two regions keeps a graph over every node of the map but a few edges of its own:
    10,000 nodes held 360 KB in Python integers a graph, and a run cuts hundreds of such roadmaps."""
    import tracemalloc

    points = np.random.default_rng(0).random((10_000, 2))
    a, b = np.arange(0, 400), np.arange(1, 401)
    tracemalloc.start()
    try:
        graph = RouteGraph(points, a, b, np.linalg.norm(points[b] - points[a], axis=1))
        kept = tracemalloc.get_traced_memory()[0]
    finally:
        tracemalloc.stop()
    assert kept < 200_000
    assert graph.route(points[0], np.array([0]), points[400], np.array([400])) == list(range(401))
