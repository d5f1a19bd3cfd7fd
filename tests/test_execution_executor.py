"""The executor on the shipped house map with a hand-written beer strategy (no solver needed)."""

from __future__ import annotations


import pytest
from shapely.geometry import Point

from semplan.errors import SemplanError
from semplan.execution import Outcome, parse_scenario, register_primitive, simulate
from semplan.execution.primitives import primitive
from semplan.logic.expr import Not, Var
from semplan.logic.gr1 import Clause, Variable
from test_execution_support import RuleStrategy, beer_rule, beer_spec, beer_start



def run(house, roadmap, scenario_text: str | None = None, **kwargs):
    strategy = RuleStrategy(beer_spec(house.region_names), beer_start(), beer_rule)
    scenario = parse_scenario(scenario_text, "test.yaml") if scenario_text else None
    return simulate(strategy, house, roadmap, scenario, **kwargs)


def activities(trace) -> list[str]:
    """What the robot did, without the waiting steps."""
    return [o.words for s in trace.steps for o in s.outcomes if not o.words.startswith("stay")]


def test_beer_run_order_and_end_state(house, roadmap):
    trace = run(house, roadmap)
    assert trace.stop == "settled"
    assert activities(trace) == [
        "open bedroom_door", "go to kitchen", "go to fridge", "open fridge_door", "grab beer", "go to kitchen", "go to bedroom",
    ]
    assert trace.final_world["objects"]["beer"] == "robot"
    assert trace.final_world["region"] == "bedroom"
    # every recorded pose is a point of the map, the trace is continuous in time
    for before, after in zip(trace.steps, trace.steps[1:]):
        assert after.start_time == pytest.approx(before.end_time)
        assert after.path[0] == before.path[-1]


def test_door_closed_behind_robot_is_reopened(house, roadmap):
    trace = run(house, roadmap, "events:\n  - when: {after_passing: bedroom_door}\n    close: bedroom_door\n")
    assert activities(trace).count("open bedroom_door") == 2
    closing = [s.index for s in trace.steps if any("closes bedroom_door" in e for e in s.events)]
    reopen = [s.index for s in trace.steps if "open bedroom_door" in s.words]
    assert len(closing) == 1 and reopen[0] < closing[0] < reopen[1]
    assert trace.final_world["region"] == "bedroom" and trace.final_world["objects"]["beer"] == "robot"


def test_first_grab_fails_then_retry_succeeds(house, roadmap):
    trace = run(house, roadmap, "faults:\n  - grab: beer\n    fails: 1\n")
    grabs = [o for s in trace.steps for o in s.outcomes if o.words == "grab beer"]
    assert [g.success for g in grabs] == [False, True]
    failed_step = next(s for s in trace.steps if s.outcomes[0].words == "grab beer" and not s.outcomes[0].success)
    assert trace.steps[failed_step.index + 1].sensors["has_beer"] is False
    assert trace.final_world["objects"]["beer"] == "robot"


def test_same_seed_same_run(house, roadmap):
    text = "faults:\n  - grab: beer\n    probability: 0.5\n"
    first = run(house, roadmap, text, seed=3).to_json()
    assert run(house, roadmap, text, seed=3).to_json() == first
    outcomes = {tuple(o["success"] for s in run(house, roadmap, text, seed=s).to_json()["steps"] for o in s["outcomes"]) for s in range(6)}
    assert len(outcomes) > 1, "the fault probability should depend on the seed"


def test_broken_assumption_is_named(house, roadmap):
    spec = beer_spec(house.region_names)
    rule = Clause(Not(Var("has_beer", True)), None, "the beer never appears by itself")
    spec = spec.with_parts(env_safety=(rule,))

    def strict_rule(values, inputs):
        return None if inputs["has_beer"] else beer_rule(values, inputs)

    trace = simulate(RuleStrategy(spec, beer_start(), strict_rule), house, roadmap)
    assert trace.stop == "assumption-violated"
    assert trace.violated == [{"text": "the beer never appears by itself", "origin": None}]
    assert "the beer never appears by itself" in trace.stop_message


def test_bare_built_in_verb_is_rejected_before_the_run(house, roadmap):
    """A verb without a primitive runs as a timed action (tests/test_execution_generic_actions.py); a built-in
    verb that needs a target and has none is refused before anything moves."""
    spec = beer_spec(house.region_names)
    spec = type(spec)(spec.variables + (Variable("drop", "sys", role="action", verb="drop"),))
    with pytest.raises(SemplanError, match="'action drop' names nothing to drop"):
        simulate(RuleStrategy(spec, beer_start(), beer_rule), house, roadmap)


def test_user_primitive_from_python(house, roadmap):
    calls = []

    @register_primitive("juggle")
    def juggle(ctx, target):
        calls.append((ctx.world.region, target))
        ctx.wait(3.0)
        return Outcome(True, f"juggle {target}")

    try:
        base = beer_spec(house.region_names)
        spec = type(base)(base.variables + (Variable("juggle_beer", "sys", role="action", verb="juggle", target="beer"),))

        def rule(values, inputs):
            out = beer_rule(values, inputs)
            out["juggle_beer"] = bool(inputs["has_beer"]) and out["location"] == "bedroom" and not values.get("juggle_beer")
            return out

        trace = simulate(RuleStrategy(spec, {**beer_start(), "juggle_beer": False}, rule), house, roadmap)
        assert calls and calls[0] == ("bedroom", "beer")
        assert any(s.words == "juggle beer" for s in trace.steps)
    finally:
        from semplan.execution import primitives

        primitives._REGISTRY.pop("juggle")
    assert primitive("juggle") is None


def test_a_controller_that_starts_elsewhere_places_the_robot_there(house, roadmap):
    """The spec's start wins over the map's: the robot is put at a free point of the controller's start region."""
    strategy = RuleStrategy(beer_spec(house.region_names), {**beer_start(), "location": "kitchen"}, beer_rule)
    trace = simulate(strategy, house, roadmap)
    assert trace.initial_world["region"] == "kitchen"
    assert tuple(trace.initial_world["pose"]) == tuple(round(c, 4) for c in house.free_point_in_region("kitchen"))
    assert trace.steps[0].actual_region == "kitchen"


def test_door_closed_in_front_of_the_robot_stops_the_run_without_reentry(house, roadmap):
    # the robot drives to the door and opens it by t=4.8 s, sets off for the kitchen at t=5.8 s;
    # a moment later the door shuts in its face (tests/test_execution_reentry.py: the run carries on)
    trace = run(house, roadmap, "events:\n  - when: {at_time: 6.0}\n    close: bedroom_door\n", reenter=False)
    assert trace.stop == "blocked"
    assert "bedroom_door closed in the way" in trace.stop_message
    assert trace.stop_message.endswith("but the controller believes it is in kitchen") and trace.reentries == []
    last = trace.steps[-1]
    assert last.location == "kitchen" and last.actual_region == "bedroom"
    door = house.door("bedroom_door").opening
    # it stopped with its body just short of the door
    assert house.robot.radius <= door.distance(Point(last.path[-1])) < house.robot.radius + 0.1


def test_a_strategy_that_cannot_reenter_stops_blocked_and_says_so(house, roadmap):
    """A Strategy of the user's without ``reenter`` (this one) cannot carry on from where the robot is."""
    trace = run(house, roadmap, "events:\n  - when: {at_time: 6.0}\n    close: bedroom_door\n")
    assert trace.stop == "blocked" and "offers no re-entry" in trace.stop_message
