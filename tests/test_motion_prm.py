"""The PRM roadmap: near-optimal, collision-free, door-aware and deterministic paths."""

from __future__ import annotations

import itertools
from pathlib import Path as FsPath

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, box

from semplan.motion import ProblemDefinition, Roadmap
from semplan.motion.visibility import VisibilityGraph
from semplan.world.loader import load_floorplan
from semplan.world.model import Door, Floorplan, Obstacle, Region, Robot

HOUSE = FsPath(__file__).resolve().parent.parent / "maps" / "house.yaml"

#: points in the house that are not region centres: near furniture, in corners, in a passage
HOUSE_POINTS = [(1.0, 4.6), (11.0, 7.5), (5.0, 1.0), (6.4, 6.8), (10.6, 4.0), (3.6, 0.4)]
HOUSE_DOOR_SETS = [(), ("bedroom_door",), ("bathroom_door",), ("bedroom_door", "bathroom_door")]


@pytest.fixture(scope="module")
def house() -> Floorplan:
    return load_floorplan(str(HOUSE))


@pytest.fixture(scope="module")
def roadmap(house) -> Roadmap:
    return Roadmap.build(house, samples=2000, k=12, seed=0)


@pytest.fixture(scope="module")
def reference(house) -> VisibilityGraph:
    return VisibilityGraph(house)


def _house_queries(house):
    centres = [house.free_point_in_region(name) for name in house.region_names]
    return list(itertools.combinations(centres + HOUSE_POINTS, 2))


def _assert_clear(plan: Floorplan, path, closed_doors=()) -> None:
    """Every leg keeps the robot's disc off the obstacles as drawn and crosses no closed door."""
    legs = shapely.linestrings(np.stack([path.points[:-1], path.points[1:]], axis=1))
    drawn = shapely.union_all([o.polygon for o in plan.obstacles])
    assert (shapely.distance(legs, drawn) >= plan.robot.radius - 1e-9).all()
    for name in closed_doors:
        assert not shapely.intersects(legs, plan.door(name).opening).any(), name


# -- the house -------------------------------------------------------------------

@pytest.mark.parametrize("closed", HOUSE_DOOR_SETS, ids=lambda c: "+".join(c) or "all-open")
def test_every_house_query_is_within_one_percent_of_the_optimum(house, roadmap, reference, closed):
    reached = 0
    for start, goal in _house_queries(house):
        path = roadmap.plan(start, goal, frozenset(closed))
        best = reference.shortest_path(start, goal, closed)
        assert (path is None) == (best is None), (start, goal)
        if path is None:
            continue
        reached += 1
        assert path.start == start and path.end == goal
        # the reference is optimal over every clear path, this one included
        assert best.length * (1 - 1e-9) <= path.length <= best.length * 1.01, (start, goal)
        _assert_clear(house, path, closed)
    assert reached >= 20


def test_a_closed_door_cuts_off_the_room_behind_it(house, roadmap):
    bedroom, kitchen = house.free_point_in_region("bedroom"), house.free_point_in_region("kitchen")
    assert roadmap.plan(bedroom, kitchen) is not None
    assert roadmap.plan(bedroom, kitchen, frozenset({"bedroom_door"})) is None


def test_a_closed_container_does_not_block(house, roadmap):
    start, goal = house.robot.start, house.free_point_in_region("fridge")
    open_path = roadmap.plan(start, goal)
    assert roadmap.plan(start, goal, frozenset({"fridge_door"})).points.tolist() == open_path.points.tolist()


def test_an_unknown_door_is_refused(roadmap):
    with pytest.raises(ValueError, match="garage_door"):
        roadmap.plan((2.5, 5.0), (6.0, 2.0), frozenset({"garage_door"}))
    with pytest.raises(TypeError):
        roadmap.plan((2.5, 5.0), (6.0, 2.0), "bedroom_door")


@pytest.mark.parametrize("region", ["bedroom", "kitchen", "fridge", "living_room", "bathroom", "hallway"])
def test_a_path_to_a_region_ends_inside_it(house, roadmap, region):
    path = roadmap.plan_to_region(house.robot.start, region)
    assert path is not None and house.abstraction(*path.end) == region
    _assert_clear(house, path)


def test_a_region_behind_a_closed_door_is_out_of_reach(house, roadmap):
    assert roadmap.plan_to_region((6.0, 2.0), "bedroom", frozenset({"bedroom_door"})) is None
    with pytest.raises(KeyError):
        roadmap.plan_to_region((6.0, 2.0), "attic")


def test_goals_and_starts_in_obstacles_are_unreachable(roadmap):
    in_the_bed, in_a_wall = (1.0, 6.5), (4.0, 3.0)
    assert roadmap.plan((2.5, 5.0), in_the_bed) is None
    assert roadmap.plan(in_a_wall, (6.0, 2.0)) is None
    assert roadmap.plan((2.5, 5.0), (20.0, 1.0)) is None  # off the map


def test_the_same_seed_gives_the_same_roadmap_and_path(house, roadmap):
    again = Roadmap.build(house, samples=2000, k=12, seed=0)
    assert np.array_equal(again.nodes, roadmap.nodes) and np.array_equal(again.edges, roadmap.edges)
    start, goal = (1.0, 4.6), (11.0, 7.5)
    assert np.array_equal(again.plan(start, goal).points, roadmap.plan(start, goal).points)
    other = Roadmap.build(house, samples=2000, k=12, seed=1)
    assert not np.array_equal(other.nodes, roadmap.nodes)


def test_the_roadmap_exposes_clear_nodes_and_edges(house, roadmap):
    assert roadmap.nodes.shape[1] == 2 and len(roadmap.nodes) >= 2000
    edges = roadmap.edges
    assert edges.shape[1] == 2 and (edges[:, 0] < edges[:, 1]).all()
    assert len(np.unique(edges, axis=0)) == len(edges)
    drawn = shapely.union_all([o.polygon for o in house.obstacles])
    lines = shapely.linestrings(np.stack([roadmap.nodes[edges[:, 0]], roadmap.nodes[edges[:, 1]]], axis=1))
    assert (shapely.distance(lines, drawn) >= house.robot.radius - 1e-9).all()
    assert (shapely.distance(shapely.points(roadmap.nodes), drawn) >= house.robot.radius - 1e-9).all()


def test_corners_alone_still_find_the_optimum(house, reference):
    """Without samples the roadmap is the corners and their tangents: a visibility graph."""
    corners_only = Roadmap.build(house, samples=0)
    start, goal = (1.0, 4.6), (11.0, 7.5)
    assert corners_only.plan(start, goal).length == pytest.approx(reference.shortest_path(start, goal).length, rel=1e-4)


def test_a_problem_has_one_goal():
    with pytest.raises(ValueError):
        ProblemDefinition((0.0, 0.0))
    with pytest.raises(ValueError):
        ProblemDefinition((0.0, 0.0), goal=(1.0, 1.0), goal_region="kitchen")


# -- a map with two doors between two rooms, and a closet without one --------------

def _wall(x0: float, y0: float, x1: float, y1: float):
    return LineString([(x0, y0), (x1, y1)]).buffer(0.05, cap_style="square")


@pytest.fixture(scope="module")
def two_doors() -> Floorplan:
    """10 m x 6 m, split at x = 5 with a south door (y 1-2) and a north door (y 4-5); a sealed closet east."""
    walls = [
        box(0, 0, 10, 6).exterior.buffer(0.05, join_style="mitre"),
        _wall(5, 0, 5, 1),
        _wall(5, 2, 5, 4),
        _wall(5, 5, 5, 6),
        box(7.5, 0.5, 9.5, 2.5).exterior.buffer(0.05, join_style="mitre"),
    ]
    return Floorplan(
        path="two_doors",
        regions=(
            Region("west", box(0, 0, 5, 6), "room"),
            Region("east", box(5, 0, 10, 6), "room"),
            Region("closet", box(7.5, 0.5, 9.5, 2.5), "area", parent="east"),
        ),
        doors=(
            Door("south", ("west", "east"), LineString([(5, 1), (5, 2)])),
            Door("north", ("west", "east"), LineString([(5, 4), (5, 5)])),
        ),
        obstacles=tuple(Obstacle(f"wall{i}", p, "wall") for i, p in enumerate(walls)),
        robot=Robot(0.2, (1.0, 1.5)),
    )


@pytest.fixture(scope="module")
def two_doors_roadmap(two_doors) -> Roadmap:
    return Roadmap.build(two_doors, samples=800, seed=3)


def test_closing_the_short_way_gives_a_longer_path(two_doors, two_doors_roadmap):
    start, goal = (2.0, 1.5), (6.5, 1.5)
    direct = two_doors_roadmap.plan(start, goal)
    detour = two_doors_roadmap.plan(start, goal, frozenset({"south"}))
    assert direct.length == pytest.approx(4.5)
    assert detour.length > direct.length + 2.0
    _assert_clear(two_doors, detour, ["south"])
    best = VisibilityGraph(two_doors).shortest_path(start, goal, {"south"})
    assert detour.length <= best.length * 1.01
    assert two_doors_roadmap.plan(start, goal, frozenset({"south", "north"})) is None


def test_shortcuts_do_not_cut_through_a_closed_door(two_doors_roadmap):
    via_north = np.array([[2.0, 1.5], [4.6, 4.5], [5.4, 4.5], [7.0, 1.5]])
    south = two_doors_roadmap.checker.door_names.index("south")
    assert len(two_doors_roadmap.shortcut(via_north)) == 2
    assert two_doors_roadmap.shortcut(via_north, (south,)).tolist() == via_north.tolist()


def test_a_sealed_closet_is_unreachable(two_doors, two_doors_roadmap):
    inside = (8.5, 1.5)
    assert two_doors_roadmap.checker.points_valid(np.array([inside]))[0]
    assert two_doors_roadmap.plan((2.0, 1.5), inside) is None
    assert two_doors_roadmap.plan_to_region((2.0, 1.5), "closet") is None
    assert VisibilityGraph(two_doors).shortest_path((2.0, 1.5), inside) is None


def test_staying_put_is_a_path_of_length_zero(two_doors_roadmap):
    path = two_doors_roadmap.plan((2.0, 1.5), (2.0, 1.5))
    assert path.length == 0.0 and path.point_at(1.0) == (2.0, 1.5)
