"""The validity checker, the corners and the path type of semplan.motion."""

from __future__ import annotations

from pathlib import Path as FsPath

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, box

from semplan.motion.path import Path
from semplan.motion.space import Segments, StateSpace, ValidityChecker, convex_corners, inflate
from semplan.world.loader import load_floorplan
from semplan.world.model import Door, Floorplan, Obstacle, Region, Robot

HOUSE = FsPath(__file__).resolve().parent.parent / "maps" / "house.yaml"


@pytest.fixture(scope="module")
def house():
    return load_floorplan(str(HOUSE))


@pytest.fixture(scope="module")
def checker(house):
    return ValidityChecker(house)


@pytest.fixture(scope="module")
def raw_obstacles(house):
    """The obstacles as drawn, not grown: the exact disc test is a distance to these."""
    return shapely.union_all([o.polygon for o in house.obstacles])


xs = st.floats(0.0, 12.0, allow_nan=False)
ys = st.floats(0.0, 8.0, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(x=xs, y=ys)
def test_a_free_centre_keeps_the_whole_disc_clear(checker, raw_obstacles, house, x, y):
    """Growing is conservative: the disc around a valid centre touches no obstacle."""
    if checker.points_valid(np.array([[x, y]]))[0]:
        assert shapely.distance(shapely.Point(x, y), raw_obstacles) >= house.robot.radius - 1e-9


@settings(max_examples=300, deadline=None)
@given(x=xs, y=ys)
def test_growing_costs_little_room(checker, raw_obstacles, house, x, y):
    """A centre with a few per cent more than the radius of clearance is still valid."""
    if shapely.distance(shapely.Point(x, y), raw_obstacles) > 1.03 * house.robot.radius:
        assert checker.points_valid(np.array([[x, y]]))[0]


@settings(max_examples=200, deadline=None)
@given(x0=xs, y0=ys, x1=xs, y1=ys)
def test_a_valid_segment_keeps_the_disc_clear_all_along(checker, raw_obstacles, house, x0, y0, x1, y1):
    segment = Segments(np.array([[x0, y0]]), np.array([[x1, y1]]))
    if checker.segments_valid(segment)[0]:
        line = LineString([(x0, y0), (x1, y1)])
        assert shapely.distance(line, raw_obstacles) >= house.robot.radius - 1e-9


def test_segments_are_checked_one_by_one_as_a_batch(checker):
    """The vectorised answer equals asking shapely about each segment on its own."""
    rng = np.random.default_rng(7)
    starts = rng.uniform([0, 0], [12, 8], size=(300, 2))
    ends = starts + rng.normal(0, 1.5, size=(300, 2))
    batch = checker.segments_valid(Segments(starts, ends))
    for a, b, answer in zip(starts, ends, batch):
        inside = checker.space.contains(np.array([a, b])).all()
        assert answer == (inside and not LineString([a, b]).intersects(checker.obstacles))
    assert 0 < batch.sum() < len(batch)


def test_a_segment_batch_broadcasts_a_single_point(checker):
    point = np.array([2.5, 5.0])
    others = np.array([[3.0, 5.2], [2.5, 7.9], [10.0, 1.0]])
    assert checker.segments_valid(Segments(point, others)).tolist() == [True, False, False]


def test_door_crossings_name_the_opening_a_segment_passes(checker, house):
    doors = {name: d for d, name in enumerate(checker.door_names)}
    through_bedroom_door = Segments(np.array([[3.5, 6.0]]), np.array([[4.5, 6.0]]))
    crossings = checker.door_crossings(through_bedroom_door)
    assert crossings.shape == (1, len(house.doors))
    assert crossings[0].tolist() == [name == "bedroom_door" for name in checker.door_names]
    only_bathroom = checker.door_crossings(through_bedroom_door, [doors["bathroom_door"]])
    assert only_bathroom.tolist() == [[False]]


def test_the_state_space_is_the_box_of_the_map(house):
    space = StateSpace.of(house)
    assert (space.xmin, space.ymin, space.xmax, space.ymax) == pytest.approx((-0.05, -0.05, 12.05, 8.05))
    assert space.contains(np.array([[0.0, 0.0], [12.1, 1.0]])).tolist() == [True, False]


def test_the_corners_of_a_hole_are_no_corners():
    """Rooms are holes in the union of their walls; a path never bends at a room's inner corner."""
    frame = box(0, 0, 4, 4).difference(box(1, 1, 3, 3))
    corners = convex_corners(frame)
    assert sorted(map(tuple, corners.vertices.tolist())) == [(0, 0), (0, 4), (4, 0), (4, 4)]


def test_the_reflex_corner_of_an_l_is_no_corner():
    """Paths bend only around corners that stick out of an obstacle."""
    l_shape = box(0, 0, 4, 1).union(box(0, 0, 1, 4))
    vertices = {tuple(v) for v in convex_corners(l_shape).vertices.tolist()}
    assert (1, 1) not in vertices  # the reflex corner of the L bends no path
    assert vertices == {(0, 0), (4, 0), (4, 1), (1, 4), (0, 4)}


def test_nudged_corners_leave_the_obstacle_and_stay_close():
    grown = inflate([box(0, 0, 1, 1)], 0.2)
    corners = convex_corners(grown)
    nudged = corners.nudged(1e-4)
    distances = shapely.distance(shapely.points(nudged), grown)
    assert (distances > 0).all() and (distances <= 1e-4 + 1e-12).all()


def test_a_tangent_joins_two_corners_only_where_the_line_grazes_both():
    corners = convex_corners(box(0, 0, 1, 1))
    pairs = set(zip(*(idx.tolist() for idx in corners.tangent_pairs())))
    index = {tuple(v): i for i, v in enumerate(corners.vertices.tolist())}
    sides = {tuple(sorted((index[a], index[b]))) for a, b in [((0, 0), (1, 0)), ((1, 0), (1, 1)), ((1, 1), (0, 1)), ((0, 1), (0, 0))]}
    assert pairs == sides  # the diagonals cut through the square
    assert corners.tangent_towards(np.array([3.0, 0.5])).sum() == 2


def _pillars(side: int):
    """The corners of ``side`` x ``side`` square pillars 1 m apart: 4 side² corners, a grid building's kind."""
    return convex_corners(shapely.union_all([box(i, j, i + 0.5, j + 0.5) for i in range(side) for j in range(side)]))


def test_tangent_pairs_tested_block_by_block_are_those_of_all_pairs_at_once():
    corners = _pillars(6)
    a, b = np.triu_indices(len(corners.vertices), 1)
    keep = corners._tangent_at(a, b) & corners._tangent_at(b, a)
    for block in (1, 50, 1_000, 10**6):
        found = corners.tangent_pairs(block)
        assert np.array_equal(found[0], a[keep]) and np.array_equal(found[1], b[keep])


def test_tangent_pairs_of_many_corners_take_memory_by_the_block_not_by_all_pairs():
    """2,304 corners are 2.65 million pairs, about 230 MB tested at once (a 225-room building's 8,064 took 2.8 GB)."""
    import tracemalloc

    corners = _pillars(24)
    assert len(corners.vertices) == 2304
    tracemalloc.start()
    try:
        corners.tangent_pairs()
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 80 * 2**20


def test_inflation_circumscribes_the_disc_sum():
    """Every chord of the grown outline keeps at least the radius from the obstacle."""
    grown = inflate([box(0, 0, 1, 1)], 0.2)
    assert shapely.distance(grown.exterior, box(0, 0, 1, 1)) >= 0.2 - 1e-12
    assert grown.area < box(0, 0, 1, 1).buffer(0.2, quad_segs=64).area * 1.01


def test_a_map_without_doors_has_no_crossing_columns():
    plan = Floorplan("hand", (Region("room", box(0, 0, 2, 2), "room"),), obstacles=(Obstacle("b", box(0.8, 0.8, 1.2, 1.2)),), robot=Robot(0.1, (0.2, 0.2)))
    checker = ValidityChecker(plan)
    assert checker.door_crossings(Segments(np.zeros((3, 2)), np.ones((3, 2)))).shape == (3, 0)


def test_a_thin_polygon_opening_counts_as_crossed():
    plan = Floorplan(
        "hand",
        (Region("a", box(0, 0, 1, 1), "room"), Region("b", box(1, 0, 2, 1), "room")),
        doors=(Door("gate", ("a", "b"), box(0.99, 0.2, 1.01, 0.8)),),
        robot=Robot(0.05, (0.2, 0.5)),
    )
    checker = ValidityChecker(plan)
    assert checker.door_crossings(Segments(np.array([[0.5, 0.5]]), np.array([[1.5, 0.5]]))).tolist() == [[True]]


# -- Path ------------------------------------------------------------------------

def test_path_length_and_ends():
    path = Path(np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]]))
    assert path.length == pytest.approx(7.0)
    assert path.start == (0.0, 0.0) and path.end == (3.0, 4.0)
    assert path.point_at(-1.0) == (0.0, 0.0) and path.point_at(99.0) == (3.0, 4.0)
    assert path.point_at(3.0) == pytest.approx((3.0, 0.0))
    assert path.point_at(5.5) == pytest.approx((3.0, 2.5))


def test_a_one_point_path_is_allowed_and_an_empty_one_is_not():
    assert Path(np.array([[1.0, 2.0]])).point_at(0.3) == (1.0, 2.0)
    with pytest.raises(ValueError):
        Path(np.empty((0, 2)))


def test_the_points_of_a_path_cannot_be_changed_behind_its_back():
    source = np.array([[0.0, 0.0], [1.0, 0.0]])
    path = Path(source)
    source[1, 0] = 5.0
    assert path.length == 1.0
    with pytest.raises(ValueError):
        path.points[0, 0] = 3.0


points = st.lists(st.tuples(st.floats(-10, 10), st.floats(-10, 10)), min_size=1, max_size=8)


@settings(max_examples=200, deadline=None)
@given(waypoints=points, s=st.floats(-1, 200), t=st.floats(-1, 200))
def test_point_at_moves_no_faster_than_arc_length(waypoints, s, t):
    path = Path(np.array(waypoints))
    p, q = np.array(path.point_at(s)), np.array(path.point_at(t))
    clamp = lambda v: min(max(v, 0.0), path.length)  # noqa: E731
    assert np.linalg.norm(p - q) <= abs(clamp(s) - clamp(t)) + 1e-9
    assert _distance_to_polyline(p, path.points) < 1e-7


def _distance_to_polyline(point: np.ndarray, waypoints: np.ndarray) -> float:
    if len(waypoints) == 1:
        return float(np.linalg.norm(point - waypoints[0]))
    a, b = waypoints[:-1], waypoints[1:]
    span = b - a
    squared = np.einsum("ij,ij->i", span, span)
    t = np.clip(np.einsum("ij,ij->i", point - a, span) / np.where(squared > 0, squared, 1.0), 0.0, 1.0)
    return float(np.min(np.linalg.norm(a + t[:, None] * span - point, axis=1)))


@settings(max_examples=100, deadline=None)
@given(waypoints=points)
def test_point_at_the_cumulative_lengths_gives_the_waypoints(waypoints):
    path = Path(np.array(waypoints))
    for point, s in zip(path.points, path.cumulative):
        assert np.allclose(path.point_at(float(s)), point)
