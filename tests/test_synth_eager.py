"""Eager strategies (docs/synthesis.md, "Eager strategies"): the robot works toward its goal whenever it can.

The controller waits on an environment liveness assumption only where no move
makes progress, and a goal met by the state it is in (a condition that is
false, a goal reached) does not cost the robot a step of standing still.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from semplan.execution import load_scenario, simulate
from semplan.logic.expr import Var
from semplan.logic.gr1 import Clause, GR1Spec, Variable
from semplan.spec import compile_file
from semplan.synthesis.explicit import extract_explicit
from semplan.synthesis.solver import synthesize
from semplan.synthesis.verifier import verify
from solved_tasks import solved_task

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def clean():
    return solved_task(ROOT / "specs" / "clean.spec")


def cleaned(trace) -> list[tuple[int, str]]:
    return [(s.index, o.target) for s in trace.steps for o in s.outcomes if o.verb == "clean" and o.success]


def test_the_robot_cleans_while_the_person_sits_in_the_living_room(clean):
    """The person never leaves the living room; the robot does not wait for that to clean the other rooms."""
    spec, strategy, floorplan, roadmap = clean
    trace = simulate(strategy, floorplan, roadmap, load_scenario(str(ROOT / "scenarios" / "clean-person-stays.yaml")),
                     max_steps=14)
    done = cleaned(trace)
    assert [t for _, t in done[:2]] == ["kitchen", "bathroom"], trace.steps
    # dirt appears at steps 2-3; the bedroom door is opened at step 4, the kitchen cleaned on arrival at step 6
    assert done[0][0] <= 6 and done[1][0] <= 8
    assert not any(s.goal is None for s in trace.steps)


def test_no_step_stands_still_after_a_goal_met_by_the_current_state(clean):
    """Cleaning is read on the current state; the step after it heads for the next dirty room at once."""
    spec, strategy, floorplan, roadmap = clean
    trace = simulate(strategy, floorplan, roadmap, load_scenario(str(ROOT / "scenarios" / "clean-person-stays.yaml")),
                     max_steps=12)
    first = cleaned(trace)[0][0]
    assert trace.steps[first + 1].moved, trace.steps[first + 1].words


def test_the_eager_controller_passes_the_independent_verifier(clean):
    spec, strategy, _, _ = clean
    controller = extract_explicit(strategy)
    assert verify(spec, controller).ok


def test_waiting_is_on_a_named_assumption_only_where_no_move_makes_progress(clean):
    """In the living room with the person there and only the living room dirty, the robot can only wait."""
    spec, strategy, _, _ = clean
    goal = next(j for j, c in enumerate(spec.sys_liveness) if "living_room_dirty" in c.text)
    values = {v.name: False for v in spec.variables}
    values.update(location="living_room", living_room_dirty=True, person_in_living_room=True, bathroom_door_open=True)
    state = strategy.reenter(values, goal)
    assert state is not None
    inputs = {v.name: values[v.name] for v in spec.inputs}
    assumption = strategy.waiting_on(state, inputs)
    assert assumption is not None and "person_in_living_room" in spec.env_liveness[assumption].text
    # once the person has gone, cleaning the living room is progress, not a wait
    assert strategy.waiting_on(state, {**inputs, "person_in_living_room": False}) is None


def test_a_state_the_attractor_holds_by_breaking_the_environments_rule_breaks_it():
    """The environment's safety may read the robot's next outputs (slugs allows it): ``cpre`` then counts a move
    that breaks that rule as winning, so every state is in the goal's attractor. The strategy must take such a
    move where it is the only one, not a later layer's move that stands still: here it kept the rule and never
    met its one goal, a losing play of a winning strategy."""
    spec = GR1Spec(variables=(Variable("a", "env"), Variable("d", "sys"), Variable("f", "sys")), name="next-outputs",
                   env_init=(), sys_init=(), env_safety=(Clause(Var("f", True), None, "assume next f"),), sys_safety=(),
                   env_liveness=(), sys_liveness=(Clause(Var("d", False), None, "infinitely often d"),))
    result = synthesize(spec, counterstrategy=False)
    assert result.realizable
    strategy, state = result.strategy, result.strategy.initial({"a": False})
    won = False
    for _ in range(6):
        following = strategy.successor(state, {"a": False})
        assert following is not None
        won |= bool(state.values["d"]) or not following.values["f"]  # goal met, or the environment's rule broken
        state = following
    assert won


def test_the_explicit_machine_says_what_its_moves_wait_for(clean, tmp_path):
    """The machine keeps, per transition, the assumption the strategy's move waits for (JSON round trip too),
    and a run on it names the assumption as a run on the symbolic strategy does."""
    from semplan.synthesis.controller import ExplicitController, domain_values

    spec, strategy, floorplan, roadmap = clean
    machine = extract_explicit(strategy)
    waiting = [(sid, t) for sid, ts in machine.transitions.items() for t in ts if t.waits is not None]
    assert waiting, "the cleaning task waits on the person somewhere"
    again = ExplicitController.from_json(machine.to_json(), spec)
    assert again.transitions == machine.transitions
    for state_id, transition in waiting[:20]:
        state = machine.state(state_id)
        # the cube's don't-cares may take any value: the first of each domain
        inputs = {v.name: transition.inputs.get(v.name, domain_values(v)[0]) for v in spec.inputs}
        assert strategy.waiting_on(strategy.retarget(state, state.goal), inputs) == transition.waits
    # the living room dirty and the person never leaving it: the robot ends up waiting for the person
    path = tmp_path / "stays.yaml"
    path.write_text("person: living_room\nsensors: {kitchen_dirty: true, bathroom_dirty: false, living_room_dirty: true}\n")
    symbolic = simulate(strategy, floorplan, roadmap, load_scenario(str(path)), max_steps=12, goal_order="counter")
    explicit = simulate(machine, floorplan, roadmap, load_scenario(str(path)), max_steps=12)
    waited = [s.waiting_for for s in explicit.steps]
    assert any(waited) and waited == [s.waiting_for for s in symbolic.steps]
