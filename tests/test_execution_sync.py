"""Synchronisation policies: passing through a region on the way must not hijack a move by default.

The map has two rooms, west and east, joined by an open passage, and a small
area ``porch`` inside east right at the passage, so the straight way from west
to east crosses the porch. An alarm sounds while the robot is in the porch;
the strategy retreats to west whenever it hears the alarm.
"""

from __future__ import annotations

import pytest

from semplan.execution import SYNC_POLICIES, parse_scenario, simulate
from semplan.execution.policies import SAMPLING_PERIOD
from semplan.logic.gr1 import EnumDomain, GR1Spec, Variable
from semplan.motion.roadmap import Roadmap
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


def strategy(regions):
    spec = GR1Spec(
        (Variable("location", "sys", EnumDomain(regions), "location"), Variable("alarm", "env", role="sensor")),
        name="retreat on alarm",
    )

    def rule(values, inputs):
        return {"location": "west" if inputs["alarm"] else "east"}

    return RuleStrategy(spec, {"location": "west"}, rule)


def run(world, sync, max_steps=6):
    floorplan, roadmap = world
    scenario = parse_scenario(SCENARIO, "alarm.yaml")
    return simulate(strategy(floorplan.region_names), floorplan, roadmap, scenario, sync=sync, max_steps=max_steps)


def test_the_straight_way_crosses_the_porch(world):
    trace = run(world, "on-completion")
    assert "porch" in trace.steps[1].regions_crossed


def test_default_policy_finishes_the_move(world):
    trace = run(world, "on-completion")
    move = trace.steps[1]
    assert move.words == "go to east" and move.outcomes[0].success
    assert move.actual_region == "east"
    # the alarm rang and stopped while the robot drove on; the controller never heard it
    assert any("alarm becomes true" in e for e in move.events) and any("alarm becomes false" in e for e in move.events)
    assert all(s.sensors["alarm"] is False for s in trace.steps)
    assert all(s.location != "west" for s in trace.steps[1:])
    assert trace.final_world["region"] == "east"


def test_region_change_policy_lets_the_porch_hijack_the_move(world):
    trace = run(world, "on-region-change")
    move = trace.steps[1]
    assert move.outcomes[0].interrupted_in == "porch" and move.actual_region == "porch"
    assert trace.steps[2].sensors["alarm"] is True and trace.steps[2].location == "west"


def test_periodic_policy_samples_mid_move(world):
    trace = run(world, "periodic", max_steps=20)
    moves = [s for s in trace.steps if s.outcomes[0].verb == "move"]
    assert all(s.end_time - s.start_time <= SAMPLING_PERIOD + 1e-6 for s in moves)
    # sampled while crossing the porch, the alarm turns the robot back
    heard = next(s for s in trace.steps if s.sensors["alarm"])
    assert heard.location == "west"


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


@pytest.mark.parametrize("sync", ["on-completion", "on-region-change"])
def test_compiled_spec_and_synthesized_controller(tmp_path, sync):
    """The same story with a real spec: the controller never chooses the porch, but the way east crosses it."""
    from semplan.spec import compile_file
    from semplan.synthesis.solver import synthesize

    (tmp_path / "passage.yaml").write_text(MAP)
    (tmp_path / "alarm.spec").write_text(SPEC)
    spec = compile_file(str(tmp_path / "alarm.spec"))
    result = synthesize(spec, counterstrategy=False)
    assert result.realizable
    floorplan = load_floorplan(spec.metadata["map"])
    roadmap = Roadmap.build(floorplan, samples=400, k=12, seed=1)
    trace = simulate(result.strategy, floorplan, roadmap, parse_scenario(SCENARIO, "alarm.yaml"), sync=sync, max_steps=8)
    first_move = next(s for s in trace.steps if s.location == "east")
    assert "porch" in first_move.regions_crossed
    heard = [s for s in trace.steps if s.sensors["alarm"]]
    if sync == "on-completion":
        assert first_move.actual_region == "east" and not heard
        assert [s.location for s in trace.steps[first_move.index:]] == ["east"] * (len(trace.steps) - first_move.index)
    else:
        assert first_move.actual_region == "porch"
        assert heard and heard[0].location == "west" and heard[0].words == "go to west"
