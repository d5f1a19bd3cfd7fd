"""Counterstrategies of unrealizable specs: lawful moves, every system answer covered, the blocked goal never met on the loop."""

from __future__ import annotations


import pytest

from semplan.logic.expr import Compare, Not, Or, Var, evaluate
from semplan.logic.gr1 import Clause, EnumDomain, GR1Spec, Variable
from semplan.render.dot import counterstrategy_to_dot
from semplan.synthesis.solver import Solver, synthesize

from slugs_examples import example_params
UNREALIZABLE = [
    "unrealizable1.slugsin",
    "baby_network.slugsin",
    "example_outermost_fixed_point_unrealizability.slugsin",
    "converted/specification_debugging_examples__section_3_2_errorneous_spec.slugsin",
    "converted/unrealizable_waiter.slugsin",
    "converted/unrealizable_waiter2.slugsin",
]


def fridge() -> GR1Spec:
    """The robot must get to the fridge, behind a door the environment may keep closed forever."""
    loc = lambda v, p=False: Compare("location", "==", v, p)  # noqa: E731
    door = Var("fridge_door_open")
    return GR1Spec(
        variables=(
            Variable("fridge_door_open", "env", role="openable", target="fridge_door"),
            Variable("location", "sys", EnumDomain(("kitchen", "fridge")), role="location"),
        ),
        env_init=(Clause(Not(door)),),
        sys_init=(Clause(loc("kitchen")),),
        sys_safety=(Clause(Or((door, Not(loc("fridge", True)), loc("fridge"))), text="enter the fridge only when open"),),
        sys_liveness=(Clause(loc("kitchen"), text="go to kitchen"), Clause(loc("fridge"), text="go to fridge")),
        name="fridge",
    )


def cases():
    return [pytest.param(fridge, id="fridge"), *example_params(UNREALIZABLE)]


def holds(clauses, now, nxt=None) -> bool:
    return all(evaluate(c.formula, now, nxt) for c in clauses)


@pytest.mark.parametrize("make", cases())
def test_counterstrategy_is_lawful_and_complete(make):
    spec = make()
    solver = Solver(spec)
    result = solver.solve(counterstrategy=True)
    assert not result.realizable
    counter = result.counterstrategy
    assert counter.initial_ids and not counter.truncated
    for sid in counter.initial_ids:
        assert holds(spec.env_init, counter.state(sid).values)
    game, bdd = solver.game, solver.game.bdd
    for s in counter.states:
        nexts = [counter.state(t) for t in counter.successors[s.id]]
        inputs = {tuple(n.values[v.name] for v in spec.inputs) for n in nexts}
        assert len(inputs) <= 1, "the environment commits to one input per state"
        for n in nexts:
            assert holds(spec.env_safety, s.values, n.values)
            assert holds(spec.sys_safety, s.values, n.values)
        # every answer the system's safety allows to that input is listed
        if nexts:
            here = solver.encoding.encode(s.values)
            chosen = solver.encoding.encode({v.name: nexts[0].values[v.name] for v in spec.inputs})
            answers = bdd.let({**here, **{game.prime_map[k]: v for k, v in chosen.items()}}, game.sys_trans)
            assert answers.count(len(game.outputs_next)) == len({tuple(sorted(n.values.items())) for n in nexts})
    play, loop = counter.playout()
    if loop is not None:
        cycle = play[loop:] + [play[loop]]
        goal = spec.sys_liveness[cycle[0].goal].formula if spec.sys_liveness else None
        for a, b in zip(cycle, cycle[1:]):
            if goal is not None:
                assert not evaluate(goal, a.values, b.values), "the blocked goal happens on the loop"
        for assumption in spec.env_liveness:
            assert any(evaluate(assumption.formula, a.values, b.values) for a, b in zip(cycle, cycle[1:]))
    assert counter.explain()
    assert counterstrategy_to_dot(counter).startswith("digraph")


def test_playout_names_the_door_and_the_goal():
    words = " ".join(synthesize(fridge()).counterstrategy.explain())
    assert "keeps fridge_door closed" in words
    assert "goal 2 'go to fridge'" in words


def test_counterstrategy_json_round_trip_fields():
    doc = synthesize(fridge()).counterstrategy.to_json()
    assert doc["format"] == "semplan-counterstrategy" and doc["semantics"] == "default"
    assert {"id", "values", "blocked_goal", "assumption", "successors"} <= set(doc["states"][0])


def test_unanswerable_start_names_the_input():
    person = Var("person_in_hall")
    loc = lambda v: Compare("location", "==", v)  # noqa: E731
    spec = GR1Spec(
        variables=(Variable("person_in_hall", "env", role="sensor"),
                   Variable("location", "sys", EnumDomain(("kitchen", "hall")), role="location")),
        sys_init=(Clause(loc("kitchen")), Clause(Or((Not(person), loc("hall"))))),
        name="start",
    )
    words = " ".join(synthesize(spec).counterstrategy.explain())
    assert "starts with person_in_hall" in words
