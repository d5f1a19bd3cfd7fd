"""Synchronisation policies, and moves that stay in the regions the controller chose.

The map has two rooms, west and east, joined by an open passage, and a small
area ``porch`` inside east right at the passage, so the straight way from west
to east crosses the porch. An alarm sounds while the robot is in the porch;
the strategy retreats to west whenever it hears the alarm. A move from west to
east must not pass the porch (a region the controller did not choose): the
robot drives round it under every policy. A planner that cuts through the
porch anyway is caught by the run monitor.
"""

from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import Point

from semplan.execution import parse_scenario, simulate
from semplan.logic.gr1 import EnumDomain, GR1Spec, Variable
from semplan.motion.path import Path
from semplan.motion.roadmap import Roadmap
from semplan.runtime.policies import SAMPLING_PERIOD, SYNC_POLICIES
from semplan.world.loader import load_floorplan
from test_execution_support import RuleStrategy

MAP = """\
name: passage
robot: {radius: 0.2, speed: 0.5, start: [1.0, 2.0]}
regions:
  west:  {box: [0, 0, 4, 4]}
  east:  {box: [4, 0, 10, 4]}
  porch: {box: [4, 1.2, 5.2, 2.8]}
walls:
  - {name: outer, points: [[0, 0], [10, 0], [10, 4], [0, 4]], thickness: 0.1, closed: true}
"""

SCENARIO = """\
events:
  - when: {robot_enters: porch}
    set: {alarm: true}
  - when: {robot_leaves: porch}
    set: {alarm: false}
"""


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    path = tmp_path_factory.mktemp("maps") / "passage.yaml"
    path.write_text(MAP)
    floorplan = load_floorplan(str(path))
    return floorplan, Roadmap.build(floorplan, samples=400, k=12, seed=1)


class ThroughThePorch:
    """A planner that ignores the regions a move may use and cuts through the porch's middle."""

    def __init__(self, floorplan):
        self.floorplan = floorplan

    def plan(self, start, goal, closed_doors=frozenset()):
        return Path(np.array([start, (4.6, 2.0), goal]))

    def plan_to_region(self, start, region, closed_doors=frozenset()):
        return self.plan(start, self.floorplan.free_point_in_region(region))

    def within(self, regions):
        return self


def strategy(regions):
    spec = GR1Spec(
        (Variable("location", "sys", EnumDomain(regions), "location"), Variable("alarm", "env", role="sensor")),
        name="retreat on alarm",
    )

    def rule(values, inputs):
        return {"location": "west" if inputs["alarm"] else "east"}

    return RuleStrategy(spec, {"location": "west"}, rule)


def run(world, sync, max_steps=6, planner=None):
    floorplan, roadmap = world
    scenario = parse_scenario(SCENARIO, "alarm.yaml")
    return simulate(strategy(floorplan.region_names), floorplan, planner or roadmap, scenario, sync=sync,
                    max_steps=max_steps)


def in_porch(floorplan, trace) -> bool:
    return any(floorplan.abstraction(*p) == "porch" for s in trace.steps for p in s.path)


@pytest.mark.parametrize("sync", ["on-completion", "on-region-change", "periodic"])
def test_the_way_east_goes_round_the_porch(world, sync):
    floorplan, _ = world
    trace = run(world, sync, max_steps=20)
    assert not in_porch(floorplan, trace)
    assert all("porch" not in s.regions_crossed for s in trace.steps)
    assert all(s.sensors["alarm"] is False for s in trace.steps)
    assert trace.final_world["region"] == "east"


def test_the_move_ends_just_past_the_passage(world):
    """The goal point is the nearest free point of east past the way in, not the far end of the room."""
    floorplan, _ = world
    move = run(world, "on-completion").steps[1]
    assert move.words == "go to east" and move.outcomes[0].success
    end = Point(move.path[-1])
    assert end.x < 5.5 and floorplan.abstraction(end.x, end.y) == "east"


def test_periodic_policy_samples_mid_move(world):
    trace = run(world, "periodic", max_steps=20)
    moves = [s for s in trace.steps if s.outcomes[0].verb == "move"]
    assert len(moves) > 1
    assert all(s.end_time - s.start_time <= SAMPLING_PERIOD + 1e-6 for s in moves)


def test_a_planner_through_the_porch_lets_the_region_change_policy_hijack_the_move(world):
    """What the restriction prevents: a way through the porch, which the region-change policy reports."""
    floorplan, _ = world
    trace = run(world, "on-region-change", planner=ThroughThePorch(floorplan))
    move = trace.steps[1]
    assert move.outcomes[0].interrupted_in == "porch" and move.actual_region == "porch"
    assert trace.steps[2].sensors["alarm"] is True and trace.steps[2].location == "west"


def test_policies_are_documented():
    assert set(SYNC_POLICIES) == {"on-completion", "on-region-change", "periodic"}
    assert all(p.description for p in SYNC_POLICIES.values())


SPEC = """\
map "passage.yaml"
sensor alarm
the robot starts in west
initially not alarm
always avoid porch
always (alarm implies in west)
infinitely often not alarm
visit east
"""


def compiled(tmp_path, map_text=MAP, spec_text=SPEC):
    from semplan.spec import compile_file
    from semplan.synthesis.solver import synthesize

    (tmp_path / "passage.yaml").write_text(map_text)
    (tmp_path / "alarm.spec").write_text(spec_text)
    spec = compile_file(str(tmp_path / "alarm.spec"))
    result = synthesize(spec, counterstrategy=False)
    assert result.realizable
    floorplan = load_floorplan(spec.metadata["map"])
    return result.strategy, floorplan, Roadmap.build(floorplan, samples=400, k=12, seed=1)


@pytest.mark.parametrize("sync", ["on-completion", "on-region-change"])
def test_compiled_spec_and_synthesized_controller(tmp_path, sync):
    """The controller never chooses the porch, and the robot never enters it: the task is done."""
    strategy, floorplan, roadmap = compiled(tmp_path)
    trace = simulate(strategy, floorplan, roadmap, parse_scenario(SCENARIO, "alarm.yaml"), sync=sync, max_steps=8)
    assert not in_porch(floorplan, trace)
    assert trace.final_world["region"] == "east"
    assert trace.outcome.task == "done" and trace.outcome.exit_code == 0
    [goal] = trace.outcome.goals
    assert goal.clause.text == "visit east" and goal.times >= 1


def test_the_monitor_stops_a_run_that_enters_a_forbidden_region(tmp_path):
    """A planner that cuts through the porch breaks 'always avoid porch' in the world: the run stops there."""
    strategy, floorplan, _ = compiled(tmp_path)
    trace = simulate(strategy, floorplan, ThroughThePorch(floorplan), None, max_steps=8)
    assert trace.stop == "guarantee-violated"
    violation = trace.outcome.violation
    assert violation.clause.text == "always avoid porch" and violation.clause.origin.line == 5
    assert violation.region == "porch" and floorplan.abstraction(*violation.point) == "porch"
    assert violation.step == trace.steps[-1].index
    assert trace.outcome.task == "derailed" and trace.outcome.exit_code == 1
    assert "alarm.spec:5" in trace.stop_message and f"step {violation.step}" in trace.stop_message


GATE_MAP = MAP.replace("porch: {box: [4, 1.2, 5.2, 2.8]}", "porch: {box: [4, 0, 5.2, 4]}")


def test_a_move_that_needs_a_third_region_fails_with_the_reason(tmp_path):
    """The porch spans the whole passage: west and east touch, but only the porch joins them."""
    strategy, floorplan, roadmap = compiled(tmp_path, GATE_MAP)
    trace = simulate(strategy, floorplan, roadmap, None, max_steps=8)
    assert trace.stop == "blocked" and not in_porch(floorplan, trace)
    assert "passes through porch, which the controller did not choose" in trace.stop_message
    # re-entered in west once; the controller chose the same move again, and nothing had changed
    assert len(trace.reentries) == 1 and "in this same state before and nothing has changed" in trace.stop_message
    assert trace.outcome.exit_code == 1
