"""Region adjacency derived from geometry: nesting, doors, and wall gaps as wide as the robot."""

from __future__ import annotations

from pathlib import Path

import pytest
from shapely.geometry import LineString, box

from semplan.world import Adjacency, Door, Obstacle, Region, load_floorplan
from semplan.world.adjacency import derive_adjacency, reachable

MAPS = Path(__file__).resolve().parent.parent / "maps"
HOUSE = load_floorplan(str(MAPS / "house.yaml"))


def test_house_adjacency_is_exactly_the_expected_set():
    assert set(HOUSE.adjacency) == {
        Adjacency("bedroom", "kitchen", "bedroom_door"),
        Adjacency("kitchen", "fridge", None),
        Adjacency("kitchen", "living_room", None),
        Adjacency("living_room", "bathroom", "bathroom_door"),
        Adjacency("living_room", "hallway", None),
    }
    assert len(HOUSE.adjacency) == 5


def test_neighbours_are_turned_towards_the_asked_region():
    assert set(HOUSE.neighbours("kitchen")) == {
        Adjacency("kitchen", "bedroom", "bedroom_door"),
        Adjacency("kitchen", "fridge", None),
        Adjacency("kitchen", "living_room", None),
    }
    assert HOUSE.neighbours("fridge") == [Adjacency("fridge", "kitchen", None)]
    with pytest.raises(KeyError):
        HOUSE.neighbours("garage")


def test_lshape_adjacency():
    plan = load_floorplan(str(MAPS / "lshape.yaml"))
    assert plan.adjacency == (Adjacency("lroom", "closet", "closet_door"),)


def _two_rooms_with_gap(width: float, furniture: tuple[Obstacle, ...] = ()):
    """Rooms left|right sharing x = 3, walled except for a gap of ``width`` centred at y = 1.5."""
    low, high = 1.5 - width / 2, 1.5 + width / 2
    regions = (Region("left", box(0, 0, 3, 3), "room"), Region("right", box(3, 0, 6, 3), "room"))
    walls = (
        Obstacle("w1", LineString([(3, 0), (3, low)]).buffer(0.05, cap_style="flat"), "wall"),
        Obstacle("w2", LineString([(3, high), (3, 3)]).buffer(0.05, cap_style="flat"), "wall"),
    )
    return regions, walls + furniture


@pytest.mark.parametrize("width, adjacent", [(0.2, False), (0.39, False), (0.41, True), (1.0, True)])
def test_open_passage_needs_a_gap_of_the_robot_diameter(width, adjacent):
    regions, obstacles = _two_rooms_with_gap(width)
    found = derive_adjacency(regions, (), obstacles, radius=0.2)
    assert found == ((Adjacency("left", "right", None),) if adjacent else ())


def test_furniture_in_front_of_a_gap_closes_the_passage():
    regions, obstacles = _two_rooms_with_gap(1.0, (Obstacle("cabinet", box(2.5, 0.9, 3.5, 2.1)),))
    assert derive_adjacency(regions, (), obstacles, radius=0.2) == ()


def test_a_door_gap_is_not_also_an_open_passage():
    regions, obstacles = _two_rooms_with_gap(1.0)
    door = Door("gate", ("left", "right"), LineString([(3, 1.0), (3, 2.0)]), initially_open=False)
    assert derive_adjacency(regions, (door,), obstacles, radius=0.2) == (Adjacency("left", "right", "gate"),)


def test_sibling_areas_touch_and_grandchildren_skip_the_grandparent():
    regions = (
        Region("room", box(0, 0, 6, 6), "room"),
        Region("nook", box(0, 0, 3, 3), "area", "room"),
        Region("corner", box(0, 0, 1, 1), "area", "nook"),
        Region("desk", box(3, 0, 5, 2), "area", "room"),
    )
    assert set(derive_adjacency(regions, (), (), radius=0.2)) == {
        Adjacency("room", "nook"),
        Adjacency("nook", "corner"),
        Adjacency("room", "desk"),
        Adjacency("nook", "desk"),
    }


def test_reachable_counts_doors_as_passable():
    edges = [Adjacency("a", "b", "door"), Adjacency("b", "c"), Adjacency("d", "e")]
    assert reachable(edges, "a") == {"a", "b", "c"}
    assert reachable(edges, "z") == {"z"}


def _grid_regions(side: int) -> tuple[Region, ...]:
    return tuple(Region(f"r{x}_{y}", box(x, y, x + 1, y + 1), "room") for y in range(side) for x in range(side))


def test_only_regions_that_touch_are_compared(monkeypatch):
    """The R-tree gives the candidate pairs: on a grid, about 4 per room instead of every pair (issue 9, item 16)."""
    from semplan.world import adjacency

    compared: list[tuple[str, str]] = []
    real = adjacency.open_passage_length

    def counting(a, b, *rest):
        compared.append((a.name, b.name))
        return real(a, b, *rest)

    monkeypatch.setattr(adjacency, "open_passage_length", counting)
    regions = _grid_regions(12)
    found = derive_adjacency(regions, (), (), radius=0.2)
    # 2 * 12 * 11 side neighbours and 2 * 11 * 11 corner neighbours, not 144 * 143 / 2 = 10296 pairs
    assert len(compared) == 2 * 12 * 11 + 2 * 11 * 11
    assert len(found) == 2 * 12 * 11  # corners share no boundary of positive length


def test_nesting_on_a_large_map_matches_the_definition():
    from semplan.world import parse_floorplan

    rooms = [f"  r{i}: {{box: [{2 * i}, 0, {2 * i + 2}, 2]}}" for i in range(60)]
    areas = [f"  a{i}: {{box: [{2 * i + 0.5}, 0.5, {2 * i + 1.5}, 1.5]}}" for i in range(0, 60, 3)]
    inner = [f"  b{i}: {{box: [{2 * i + 0.7}, 0.7, {2 * i + 1.3}, 1.3]}}" for i in range(0, 60, 6)]
    text = "robot: {radius: 0.1, start: [0.2, 0.2]}\nregions:\n" + "\n".join(rooms + areas + inner) + "\n"
    plan = parse_floorplan(text)
    parents = {r.name: r.parent for r in plan.regions}
    assert all(parents[f"r{i}"] is None for i in range(60))
    assert all(parents[f"a{i}"] == f"r{i}" for i in range(0, 60, 3))
    assert all(parents[f"b{i}"] == f"a{i}" for i in range(0, 60, 6))
