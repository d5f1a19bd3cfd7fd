"""Action primitives one by one, in the shipped house."""

from __future__ import annotations


import pytest
import shapely
from shapely.geometry import LineString, Point

from semplan.execution.context import ActionContext
from semplan.execution.coverage import coverage_lanes, free_part
from semplan.execution.primitives import known_verbs, primitive
from semplan.execution.scenario import Scenario, ScenarioRuntime
from semplan.execution.verbs import BUILT_IN_VERBS
from semplan.execution.world import HELD, SimWorld



def context(house, roadmap, region=None, scenario=None):
    world = SimWorld.initial(house)
    if region is not None:
        world.pose = house.free_point_in_region(region)
    return ActionContext(world, roadmap, ScenarioRuntime(scenario or Scenario(), seed=0), step=0)


def test_built_in_verbs():
    assert set(known_verbs()) >= {"move", "open", "close", "grab", "drop", "find", "clean", "stay"}


def test_the_light_verb_list_names_exactly_the_built_in_primitives():
    """check syntax reports actions without a primitive from BUILT_IN_VERBS, without importing the registry."""
    built_in = {verb for verb in known_verbs() if primitive(verb).__module__ == "semplan.execution.primitives"}
    assert BUILT_IN_VERBS == built_in


def test_move_goes_to_the_region_and_a_closed_door_blocks(house, roadmap):
    ctx = context(house, roadmap)
    assert not primitive("move")(ctx, "kitchen").success  # bedroom_door starts closed
    assert ctx.world.region == "bedroom"
    ctx.world.set_open("bedroom_door", True)
    outcome = primitive("move")(ctx, "kitchen")
    assert outcome.success and ctx.world.region == "kitchen"
    # the clock follows the path at the robot's speed (the recorded points cut the route's corners a little)
    assert ctx.world.time == pytest.approx(LineString(ctx.path).length / house.robot.speed, rel=1e-3)


def test_open_needs_the_robot_beside_it(house, roadmap):
    ctx = context(house, roadmap, "living_room")
    outcome = primitive("open")(ctx, "fridge_door")
    assert not outcome.success and "not within reach" in outcome.note
    ctx = context(house, roadmap, "fridge")
    assert primitive("open")(ctx, "fridge_door").success and ctx.world.open_state["fridge_door"]
    assert ctx.world.openings == [(ctx.world.time, "fridge_door", True)]
    assert primitive("close")(ctx, "fridge_door").success and not ctx.world.open_state["fridge_door"]


def test_grab_needs_an_open_container_in_reach(house, roadmap):
    ctx = context(house, roadmap, "fridge")
    outcome = primitive("grab")(ctx, "beer")
    assert not outcome.success and "closed" in outcome.note
    ctx.world.set_open("fridge_door", True)
    assert primitive("grab")(ctx, "beer").success and ctx.world.object_place["beer"] == HELD
    assert primitive("drop")(ctx, "beer").success and ctx.world.object_place["beer"] == "fridge"
    assert not primitive("drop")(ctx, "beer").success


def test_loose_object_in_another_room_is_out_of_reach(house, roadmap):
    ctx = context(house, roadmap, "kitchen")
    assert primitive("grab")(ctx, "cup").success
    assert not primitive("grab")(ctx, "book").success


def test_find_reports_where(house, roadmap):
    ctx = context(house, roadmap)
    assert primitive("find")(ctx, "beer").note == "beer is in fridge_door (closed) in fridge"
    assert not primitive("find")(ctx, "unicorn").success


def test_coverage_lanes_stay_in_the_free_part(house):
    free = free_part(house, "living_room")
    lanes = coverage_lanes(house, "living_room")
    assert len(lanes) >= 8
    for lane in lanes:
        assert free.buffer(1e-9).covers(lane)
    rows = sorted({round(lane.coords[0][1], 6) for lane in lanes})
    assert all(b - a == pytest.approx(2 * house.robot.radius) for a, b in zip(rows, rows[1:]))
    # a sweep covers most of the free area within one robot radius
    swept = shapely.union_all([lane.buffer(house.robot.radius) for lane in lanes])
    assert swept.intersection(free).area / free.area > 0.9


def test_clean_sweeps_and_comes_back_without_collisions(house, roadmap):
    ctx = context(house, roadmap, "living_room")
    start = ctx.world.pose
    outcome = primitive("clean")(ctx, "living_room")
    assert outcome.success, outcome.note
    assert ctx.world.pose == pytest.approx(start)
    obstacles = shapely.union_all([o.polygon for o in house.obstacles])
    route = LineString(ctx.path)
    # grown obstacles are polygons, so corners come a few millimetres closer than the true radius
    assert route.distance(obstacles) >= house.robot.radius - 5e-3
    assert not primitive("clean")(context(house, roadmap, "kitchen"), "living_room").success


def test_after_passing_fires_once_clear_of_the_door(house, roadmap):
    from semplan.execution import parse_scenario

    scenario = parse_scenario("events:\n  - when: {after_passing: bedroom_door}\n    close: bedroom_door\n", "s.yaml")
    ctx = context(house, roadmap, scenario=scenario)
    ctx.world.set_open("bedroom_door", True)
    assert primitive("move")(ctx, "kitchen").success
    assert ctx.world.open_state["bedroom_door"] is False
    closed_at = ctx.world.openings[-1][0]
    # when the door closed, the robot was already on the kitchen side and clear of the opening
    index = max(i for i, t in enumerate(ctx.times) if t <= closed_at)
    door = house.door("bedroom_door").opening
    assert ctx.path[index][0] > 4.0 and door.distance(Point(ctx.path[index])) > house.robot.radius


def test_faults_on_doors_and_drops(house, roadmap):
    from semplan.execution import parse_scenario

    scenario = parse_scenario("faults:\n  - {open: fridge_door, fails: 1}\n  - {drop: beer, fails: always}\n", "f.yaml")
    ctx = context(house, roadmap, "fridge", scenario)
    stuck = primitive("open")(ctx, "fridge_door")
    assert not stuck.success and "stuck" in stuck.note and not ctx.world.open_state["fridge_door"]
    assert primitive("open")(ctx, "fridge_door").success and ctx.world.open_state["fridge_door"]
    assert primitive("grab")(ctx, "beer").success
    assert not primitive("drop")(ctx, "beer").success and ctx.world.object_place["beer"] == HELD


def test_put_needs_the_object_in_hand_and_an_open_container_in_reach(house, roadmap):
    ctx = context(house, roadmap, "kitchen")
    outcome = primitive("put")(ctx, "cup in fridge_door")
    assert not outcome.success and outcome.note == "not holding cup"
    ctx.world.place_object("cup", HELD)
    outcome = primitive("put")(ctx, "cup in fridge_door")
    assert not outcome.success and outcome.note == "fridge_door is not within reach from kitchen"
    ctx = context(house, roadmap, "fridge")
    ctx.world.place_object("cup", HELD)
    outcome = primitive("put")(ctx, "cup in fridge_door")
    assert not outcome.success and outcome.note == "fridge_door is closed"
    ctx.world.set_open("fridge_door", True)
    outcome = primitive("put")(ctx, "cup in fridge_door")
    assert outcome.success and outcome.words == "put cup in fridge_door"
    assert ctx.world.object_place["cup"] == "fridge_door"
    assert ctx.world.lies_in("cup", "fridge_door") and ctx.world.lies_in("cup", "kitchen")
    assert not ctx.world.lies_in("cup", "living_room")


def test_put_in_a_room_from_an_area_nested_in_it(house, roadmap):
    ctx = context(house, roadmap, "fridge")
    ctx.world.place_object("cup", HELD)
    assert not primitive("put")(ctx, "cup in living_room").success
    assert primitive("put")(ctx, "cup in kitchen").success and ctx.world.lies_in("cup", "kitchen")


def test_a_drive_looks_only_at_the_doors_near_its_route_and_misses_none(house, roadmap):
    """Every door a drive's segments (to the next stop, and a radius ahead) touch is among doors_near."""
    from semplan.execution.context import FOLLOW_STEP, doors_near, follow_stations

    radius = house.robot.radius
    kept = []
    for start, goal in (("bedroom", "kitchen"), ("kitchen", "fridge"), ("bedroom", "bathroom"), ("living_room", "hallway")):
        route = roadmap.plan(house.free_point_in_region(start), house.free_point_in_region(goal))
        if route is None:
            continue
        stations = follow_stations(route.length)
        points = [route.point_at(s) for s in stations]
        near = doors_near(house.doors, [route.start, *points], radius + FOLLOW_STEP)
        touched = set()
        for here, there, s in zip([route.start, *points], points, stations):
            for door in house.doors:
                if door.opening.intersects(LineString([here, route.point_at(s + radius)])) or \
                        door.opening.intersects(LineString([here, there])):
                    touched.add(door.name)
        assert touched <= {d.name for d in near}
        kept.append(len(near))
    assert min(kept) < len(house.doors) == max(kept)  # it leaves out the doors far from a route, not those on it
    assert follow_stations(0.12) == pytest.approx([0.05, 0.1, 0.12]) and follow_stations(0.0) == []


@pytest.mark.parametrize("map_name", ["house", "flat", "office", "apartment", "lshape"])
def test_every_object_a_shipped_map_places_can_be_reached_from_its_region(map_name):
    """A grab of a placed object needs a free spot within REACH of it; the office's laptop once lay mid-table,
    out of reach, so every fetch of it failed in simulation while its spec was realizable."""
    from pathlib import Path

    from semplan.execution.primitives import REACH
    from semplan.motion.regions import PASS_CLEARANCE, MoveGeometry
    from semplan.world.loader import load_floorplan

    floorplan = load_floorplan(str(Path(__file__).resolve().parents[1] / "maps" / f"{map_name}.yaml"))
    geometry = MoveGeometry(floorplan, PASS_CLEARANCE)
    for thing in floorplan.objects:
        if thing.position is not None:
            spot = geometry.reach_point(thing.location, Point(thing.position), floorplan.robot.start, REACH)
            assert spot is not None, f"{map_name}: {thing.name} at {thing.position} in {thing.location}"
