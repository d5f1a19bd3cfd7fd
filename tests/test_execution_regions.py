"""Moves keep to the regions the controller chose; actions drive within reach first; runs say what was done.

``maps/flat.yaml`` has the shape of issue 8: the shortest way from the
corridor to the living room runs through the kitchen, which
``specs/avoid-kitchen.spec`` forbids.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from shapely.geometry import Point

from semplan.execution import parse_scenario, simulate
from semplan.execution.primitives import REACH
from semplan.motion.regions import regions_along
from semplan.motion.roadmap import Roadmap
from semplan.runtime.monitor import check_trace
from semplan.spec import compile_file, compile_text
from semplan.synthesis.solver import synthesize
from semplan.world.loader import load_floorplan
from test_execution_support import RuleStrategy, beer_rule, beer_spec, beer_start

ROOT = Path(__file__).resolve().parents[1]
FLAT = ROOT / "maps" / "flat.yaml"


@pytest.fixture(scope="module")
def flat():
    floorplan = load_floorplan(str(FLAT))
    return floorplan, Roadmap.build(floorplan, samples=800, k=12, seed=0)


def run_spec(spec, floorplan, roadmap, scenario=None, **kwargs):
    result = synthesize(spec, counterstrategy=False)
    assert result.realizable
    return simulate(result.strategy, floorplan, roadmap, scenario, **kwargs)


def visited(floorplan, trace) -> set[str]:
    return {floorplan.abstraction(*p) for s in trace.steps for p in s.path} - {None}


def test_the_shortest_way_to_the_living_room_crosses_the_kitchen(flat):
    """The premise of the test: an unrestricted path would pass the kitchen."""
    floorplan, roadmap = flat
    path = roadmap.plan_to_region(floorplan.robot.start, "living_room")
    assert "kitchen" in regions_along(floorplan, path)


@pytest.mark.parametrize("sync", ["on-completion", "on-region-change"])
def test_avoid_kitchen_patrol_never_enters_the_kitchen(flat, sync):
    floorplan, roadmap = flat
    spec = compile_file(str(ROOT / "specs" / "avoid-kitchen.spec"))
    trace = run_spec(spec, floorplan, roadmap, sync=sync, max_steps=12)
    assert visited(floorplan, trace) == {"corridor", "living_room", "hallway"}
    assert trace.stop == "max-steps" and trace.outcome.task == "done"
    assert [g.times >= 2 for g in trace.outcome.goals] == [True, True]
    first = next(s for s in trace.steps if s.location == "living_room")
    # it went through the corridor door, not the kitchen passage
    assert floorplan.door("corridor_door").opening.distance(Point(first.path[-1])) < 1.0


def test_a_move_into_a_nested_area_stays_inside_the_kitchen(flat):
    floorplan, roadmap = flat
    spec = compile_text(f'map "{FLAT}"\nvisit fridge_area\n', "fridge.spec")
    trace = run_spec(spec, floorplan, roadmap, max_steps=10)
    into = next(s for s in trace.steps if s.location == "fridge_area")
    assert {floorplan.abstraction(*p) for p in into.path} <= {"kitchen", "fridge_area"}
    assert trace.outcome.task == "done"


def test_open_drives_within_reach_of_the_door_first(house, roadmap):
    trace = simulate(RuleStrategy(beer_spec(house.region_names), beer_start(), beer_rule), house, roadmap, None)
    opening = next(s for s in trace.steps if s.words == "open bedroom_door")
    door = house.door("bedroom_door").opening
    start, end = Point(opening.path[0]), Point(opening.path[-1])
    assert door.distance(start) > house.robot.radius + REACH
    assert house.robot.radius < door.distance(end) <= house.robot.radius + REACH + 1e-6
    assert {house.abstraction(*p) for p in opening.path} == {"bedroom"}


WAITING = """\
map "{map}"
sensor keys_here
initially not keys_here
assume infinitely often keys_here
infinitely often (keys_here and in hallway)
"""


def test_a_goal_that_waits_for_the_environment_names_the_assumption(flat):
    floorplan, roadmap = flat
    spec = compile_text(WAITING.format(map=FLAT), "keys.spec")
    trace = run_spec(spec, floorplan, roadmap, max_steps=20)
    assert trace.stop == "settled"
    outcome = trace.outcome
    assert outcome.task == "waiting" and outcome.exit_code == 1  # the task was not done (docs/simulation.md)
    assert [w.clause.text for w in outcome.waiting_for] == ["assume infinitely often keys_here"]
    assert "keys.spec:4" in outcome.message and "never made true" in outcome.message
    # once the scenario sets the sensor, the goal is reached and the task is done
    scenario = parse_scenario("events:\n  - when: {at_step: 6}\n    set: {keys_here: true}\n", "keys.yaml")
    done = run_spec(spec, floorplan, roadmap, scenario, max_steps=20)
    assert done.outcome.task == "done" and done.outcome.goals[0].first_step >= 6


def test_a_goal_never_reached_is_a_failed_task(house, roadmap):
    spec = compile_file(str(ROOT / "specs" / "beer.spec"))
    trace = run_spec(spec, house, roadmap, max_steps=3)
    assert trace.stop == "max-steps"
    assert trace.outcome.task == "not-done" and trace.outcome.exit_code == 1
    assert any(g.times == 0 for g in trace.outcome.goals)


def test_a_finished_trace_can_be_checked_again(flat):
    """The monitor is a component of its own: checking a trace afterwards gives the executor's verdict."""
    floorplan, roadmap = flat
    spec = compile_file(str(ROOT / "specs" / "avoid-kitchen.spec"))
    trace = run_spec(spec, floorplan, roadmap, max_steps=8)
    again = check_trace(spec, trace)
    assert again.to_json() == trace.outcome.to_json()


def test_map_check_warns_about_regions_adjacent_only_through_a_third(tmp_path):
    from click.testing import CliRunner

    from semplan.cli import main
    from test_execution_sync import GATE_MAP, MAP

    gate, fine = tmp_path / "gate.yaml", tmp_path / "fine.yaml"
    gate.write_text(GATE_MAP)
    fine.write_text(MAP)
    result = CliRunner().invoke(main, ["check", "map", str(gate)])
    assert result.exit_code == 0
    assert f"{gate}: warning: west and east are adjacent only through porch" in result.output
    assert "warning" not in CliRunner().invoke(main, ["check", "map", str(fine)]).output
    assert "warning" not in CliRunner().invoke(main, ["check", "map", str(FLAT)]).output
