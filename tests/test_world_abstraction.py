"""The abstraction function A(x, y) and free points, on nested and non-convex regions."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import Point, Polygon, box

from semplan.world import Floorplan, Obstacle, Region, load_floorplan

MAPS = Path(__file__).resolve().parent.parent / "maps"
HOUSE = load_floorplan(str(MAPS / "house.yaml"))
LSHAPE = load_floorplan(str(MAPS / "lshape.yaml"))


def test_nested_area_wins_over_its_room():
    assert HOUSE.abstraction(8.0, 7.0) == "fridge"
    assert HOUSE.abstraction(6.0, 6.5) == "kitchen"
    assert HOUSE.abstraction(7.7, 7.0) == "fridge"  # on the fridge outline, inside the kitchen


def test_outside_every_region_is_none():
    assert HOUSE.abstraction(12.5, 4.0) is None
    assert HOUSE.abstraction(-0.01, 0.0) is None


def test_shared_boundary_goes_to_the_smaller_region_then_the_first_declared():
    assert HOUSE.abstraction(4.0, 6.0) == "bedroom"  # 16 m^2 beats the 20 m^2 kitchen
    assert HOUSE.abstraction(2.0, 4.0) == "bedroom"  # bedroom and bathroom are both 16 m^2; bedroom comes first


def test_l_shaped_room_excludes_its_notch():
    assert LSHAPE.abstraction(1.0, 5.0) == "lroom"
    assert LSHAPE.abstraction(5.0, 1.0) == "lroom"
    assert LSHAPE.abstraction(5.0, 5.0) is None
    assert LSHAPE.abstraction(3.0, 3.0) == "closet"


def test_free_point_of_l_shape_is_inside_it_where_the_centroid_is_not():
    centroid = LSHAPE.region("lroom").polygon.centroid
    assert LSHAPE.abstraction(centroid.x, centroid.y) != "lroom"
    x, y = LSHAPE.free_point_in_region("lroom")
    assert LSHAPE.abstraction(x, y) == "lroom"


@pytest.mark.parametrize("plan", [HOUSE, LSHAPE], ids=["house", "lshape"])
def test_free_points_are_in_their_region_and_clear_of_obstacles(plan):
    for region in plan.regions:
        x, y = plan.free_point_in_region(region.name)
        assert plan.abstraction(x, y) == region.name
        centre = Point(x, y)
        assert min(o.polygon.distance(centre) for o in plan.obstacles) >= plan.robot.radius


def test_free_point_of_room_avoids_its_nested_area():
    x, y = HOUSE.free_point_in_region("kitchen")
    assert not HOUSE.region("fridge").polygon.covers(Point(x, y))


def test_free_point_is_deterministic():
    again = load_floorplan(str(MAPS / "house.yaml"))
    assert [again.free_point_in_region(n) for n in again.region_names] == [
        HOUSE.free_point_in_region(n) for n in HOUSE.region_names
    ]


def test_free_point_falls_back_when_the_clearance_cannot_be_had():
    x, y = HOUSE.free_point_in_region("fridge", clearance=5.0)
    assert HOUSE.abstraction(x, y) == "fridge"
    assert min(o.polygon.distance(Point(x, y)) for o in HOUSE.obstacles) > 0


def test_unknown_region_is_a_key_error():
    with pytest.raises(KeyError):
        HOUSE.free_point_in_region("garage")


def test_hand_built_floorplan_needs_no_loader():
    plan = Floorplan(
        path="<memory>",
        regions=(Region("hall", box(0, 0, 4, 2), "room"), Region("mat", box(0, 0, 1, 1), "area", "hall")),
        obstacles=(Obstacle("pillar", box(1.8, 0.8, 2.2, 1.2)),),
    )
    assert plan.abstraction(0.5, 0.5) == "mat"
    x, y = plan.free_point_in_region("hall", clearance=0.2)
    assert plan.abstraction(x, y) == "hall"
    assert plan.obstacles[0].polygon.distance(Point(x, y)) >= 0.2


def _by_definition(plan: Floorplan, x: float, y: float) -> str | None:
    """The abstraction rule written out plainly, to check the indexed version against."""
    covering = [(r.polygon.area, i, r.name) for i, r in enumerate(plan.regions) if r.polygon.covers(Point(x, y))]
    return min(covering)[2] if covering else None


@settings(max_examples=300, deadline=None, derandomize=True)
@given(
    st.floats(-0.5, 12.5, allow_nan=False),
    st.floats(-0.5, 8.5, allow_nan=False),
)
def test_indexed_abstraction_agrees_with_the_definition(x, y):
    assert HOUSE.abstraction(x, y) == _by_definition(HOUSE, x, y)


@settings(max_examples=100, deadline=None, derandomize=True)
@given(st.sampled_from([4.0, 7.7, 8.95, 9.0, 0.0, 12.0, 6.3]), st.floats(-0.5, 8.5, allow_nan=False))
def test_abstraction_on_region_outlines_agrees_with_the_definition(x, y):
    assert HOUSE.abstraction(x, y) == _by_definition(HOUSE, x, y)


@st.composite
def star_rooms(draw):
    """A star-shaped, often non-convex room (corners at sorted angles, random radii) with a box inside."""
    count = draw(st.integers(5, 12))
    angles = sorted(draw(st.lists(st.floats(0, 6.28), min_size=count, max_size=count, unique=True)))
    radii = draw(st.lists(st.floats(1.0, 5.0), min_size=count, max_size=count))
    outline = Polygon([(r * math.cos(a), r * math.sin(a)) for r, a in zip(radii, angles)])
    cx, cy = draw(st.floats(-1, 1)), draw(st.floats(-1, 1))
    return outline, box(cx - 0.3, cy - 0.3, cx + 0.3, cy + 0.3)


@settings(max_examples=80, deadline=None, derandomize=True)
@given(star_rooms())
def test_free_point_of_a_non_convex_room_is_inside_it_and_outside_its_nested_area(shapes):
    outline, inner = shapes
    assume(outline.is_valid and outline.contains(inner))
    plan = Floorplan("<star>", regions=(Region("room", outline, "room"), Region("alcove", inner, "area", "room")))
    x, y = plan.free_point_in_region("room", clearance=0.1)
    assert plan.abstraction(x, y) == "room"
    assert not inner.covers(Point(x, y))


@pytest.mark.parametrize("floorplan", [HOUSE, LSHAPE], ids=["house", "lshape"])
def test_points_located_together_get_the_regions_they_get_one_by_one(floorplan):
    """A drive locates all its stops in one query; it must agree with A(x, y) on boundaries, nests and gaps."""
    x0, y0, x1, y1 = -1.0, -1.0, 13.0, 11.0  # a margin around both maps
    points = [(x0 + (x1 - x0) * i / 56, y0 + (y1 - y0) * j / 44) for i in range(57) for j in range(45)]
    points += [(8.0, 7.0), (7.7, 7.0), (4.0, 6.0), (2.0, 4.0), (12.5, 4.0), (3.0, 3.0), (5.0, 5.0)]
    together = floorplan.abstraction_of_points(points)
    assert together == [floorplan.abstraction(x, y) for x, y in points]
    assert len(set(together)) >= 3 and None in together
    assert floorplan.abstraction_of_points([]) == []
