"""The exact reference planner against a brute-force one built here from other parts.

The brute force uses every vertex of the grown obstacles (not only convex
ones), every pair of them (no tangent pruning), shapely's ``covered_by`` on
the free space instead of an interior test, and networkx instead of the A*
of semplan.motion.graph, so an error in the reference's shortcuts shows up
as a length mismatch.
"""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, box

from semplan.motion.space import inflate
from semplan.motion.visibility import VisibilityGraph
from semplan.world.model import Door, Floorplan, Obstacle, Region, Robot


def _wall(x0: float, y0: float, x1: float, y1: float, thickness: float = 0.1):
    return LineString([(x0, y0), (x1, y1)]).buffer(thickness / 2, cap_style="square")


@pytest.fixture(scope="module")
def studio() -> Floorplan:
    """A 6 m x 4 m studio: a partition with a door gap, a table and a sofa."""
    walls = [
        shapely.Polygon([(0, 0), (6, 0), (6, 4), (0, 4)]).exterior.buffer(0.05, join_style="mitre"),
        _wall(3, 0, 3, 1.8),
        _wall(3, 2.6, 3, 4),
    ]
    furniture = [box(1.0, 1.2, 1.8, 2.4), shapely.Polygon([(4, 0.6), (5.2, 1.0), (4.8, 1.8)])]
    return Floorplan(
        path="studio",
        regions=(Region("west", box(0, 0, 3, 4), "room"), Region("east", box(3, 0, 6, 4), "room")),
        doors=(Door("gap", ("west", "east"), LineString([(3, 1.8), (3, 2.6)])),),
        obstacles=tuple(Obstacle(f"wall{i}", p, "wall") for i, p in enumerate(walls))
        + tuple(Obstacle(f"item{i}", p) for i, p in enumerate(furniture)),
        robot=Robot(0.2, (0.5, 0.5)),
    )


def _brute_force_length(plan: Floorplan, start, goal, closed: set[str]) -> float | None:
    grown = inflate([o.polygon for o in plan.obstacles], plan.robot.radius)
    xmin, ymin, xmax, ymax = shapely.total_bounds([r.polygon for r in plan.regions] + [o.polygon for o in plan.obstacles])
    free = box(xmin, ymin, xmax, ymax).difference(grown)
    vertices = [tuple(c) for part in shapely.get_parts(grown) for c in shapely.get_coordinates(part)]
    nodes = sorted(set(vertices) | {tuple(start), tuple(goal)})
    closed_openings = [d.opening for d in plan.doors if d.name in closed]
    graph = nx.Graph()
    graph.add_nodes_from(nodes)
    pairs = list(itertools.combinations(nodes, 2))
    lines = shapely.linestrings([[a, b] for a, b in pairs])
    usable = shapely.covered_by(lines, free)
    for opening in closed_openings:
        usable &= ~shapely.intersects(lines, opening)
    for (a, b), ok in zip(pairs, usable):
        if ok:
            graph.add_edge(a, b, weight=float(np.hypot(a[0] - b[0], a[1] - b[1])))
    try:
        return nx.dijkstra_path_length(graph, tuple(start), tuple(goal))
    except nx.NetworkXNoPath:
        return None


QUERIES = [
    ((0.5, 0.5), (5.5, 3.5)),
    ((0.5, 3.5), (5.5, 0.4)),
    ((2.0, 0.4), (0.6, 3.0)),  # around the table, same room
    ((4.0, 3.0), (4.6, 0.3)),  # around the sofa's far tip
]


@pytest.mark.parametrize(("start", "goal"), QUERIES)
@pytest.mark.parametrize("closed", [set(), {"gap"}])
def test_the_reference_equals_brute_force(studio, start, goal, closed):
    expected = _brute_force_length(studio, start, goal, closed)
    path = VisibilityGraph(studio).shortest_path(start, goal, closed)
    if expected is None:
        assert path is None
    else:
        assert path is not None and path.length == pytest.approx(expected, rel=1e-9)
        assert path.start == pytest.approx(start) and path.end == pytest.approx(goal)


def test_a_closed_gap_separates_the_rooms(studio):
    reference = VisibilityGraph(studio)
    assert reference.shortest_path((0.5, 0.5), (5.5, 3.5)) is not None
    assert reference.shortest_path((0.5, 0.5), (5.5, 3.5), {"gap"}) is None


def test_a_goal_inside_an_obstacle_has_no_path(studio):
    assert VisibilityGraph(studio).shortest_path((0.5, 0.5), (1.4, 1.8)) is None


def test_in_plain_sight_the_path_is_the_segment(studio):
    path = VisibilityGraph(studio).shortest_path((0.5, 0.5), (2.5, 0.5))
    assert path.points.tolist() == [[0.5, 0.5], [2.5, 0.5]]
