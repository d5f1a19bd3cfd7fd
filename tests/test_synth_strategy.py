"""Synthesized controllers implement their specs: explicit extraction, minimization, the symbolic strategy."""

from __future__ import annotations

import random

import pytest

from semplan.logic.expr import And, Compare, Not, Or, Var, evaluate
from semplan.logic.gr1 import Clause, EnumDomain, GR1Spec, Variable
from semplan.synthesis.explicit import extract_explicit, minterm_masks
from semplan.synthesis.solver import synthesize
from semplan.synthesis.verifier import verify

from slugs_examples import example_params
REALIZABLE = [
    "networks.slugsin",
    "firefighting.slugsin",
    "converted/water_reservoir.slugsin",
    "converted/specification_debugging_examples__single_robot_scenario.slugsin",
    "twoDimensionalCost/simple1.slugsin",
]


def corridor() -> GR1Spec:
    """A robot in a corridor of four cells that must visit both ends; a door the environment opens infinitely often."""
    cells = ("a", "b", "c", "d")
    loc = lambda v, p=False: Compare("location", "==", v, p)  # noqa: E731
    moves = []
    for i, c in enumerate(cells):
        near = [cells[k] for k in (i - 1, i, i + 1) if 0 <= k < len(cells)]
        moves.append(Clause(Or((Not(loc(c)), Or(tuple(loc(n, True) for n in near)))), text=f"moves from {c}"))
    door = Var("door_open")
    return GR1Spec(
        variables=(
            Variable("door_open", "env", role="openable", target="door"),
            Variable("location", "sys", EnumDomain(cells), role="location"),
            Variable("wave", "sys", role="action", verb="wave", target="hand"),
        ),
        sys_init=(Clause(loc("a")),),
        sys_safety=tuple(moves) + (
            Clause(Or((door, Not(And((loc("b"), loc("c", True)))))), text="pass the door only when open"),
        ),
        env_liveness=(Clause(door, text="the door opens"),),
        sys_liveness=(Clause(loc("a"), text="go to a"), Clause(loc("d"), text="go to d")),
        name="corridor",
    )


def specs():
    return [pytest.param(corridor, id="corridor"), *example_params(REALIZABLE)]


def test_an_explicit_machine_starts_in_every_region_the_spec_allows():
    """A spec starting the robot in b or c: a start in each (the robot on site decides), lazy in the rest (wave off)."""
    loc = lambda v: Compare("location", "==", v)  # noqa: E731
    strategy = synthesize(corridor().with_parts(sys_init=(Clause(Or((loc("b"), loc("c")))),))).strategy
    machine = extract_explicit(strategy)
    starts = [machine.state(i).values for i in machine.initial_ids]
    assert sorted(v["location"] for v in starts) == ["b", "c"] and not any(v["wave"] for v in starts)
    assert machine.initial({"location": "c"}).values["location"] == "c"
    assert machine.initial({"location": "a"}) is None


@pytest.mark.parametrize("make", specs())
@pytest.mark.parametrize("minimize", [False, True])
def test_explicit_controller_passes_the_verifier(make, minimize):
    spec = make()
    result = synthesize(spec)
    assert result.realizable and result.semantics == "default"
    controller = extract_explicit(result.strategy, minimize=minimize)
    assert controller.initial_ids
    report = verify(spec, controller)
    assert report.ok, report


def test_minimization_merges_only_equal_values():
    spec = corridor()
    full = extract_explicit(synthesize(spec).strategy)
    small = extract_explicit(synthesize(spec).strategy, minimize=True)
    assert len(small.states) <= len(full.states)
    assert {tuple(sorted(s.values.items())) for s in small.states} == {tuple(sorted(s.values.items())) for s in full.states}


def test_symbolic_strategy_play_respects_safety_and_reaches_goals():
    spec = corridor()
    strategy = synthesize(spec).strategy
    rng = random.Random(7)
    state = strategy.initial({"door_open": False})
    assert state.values["location"] == "a" and not state.values["wave"]
    visited = set()
    for step in range(200):
        door = step % 5 == 0 or rng.random() < 0.2
        nxt = strategy.successor(state, {"door_open": door})
        assert nxt is not None
        for clause in spec.sys_safety:
            assert evaluate(clause.formula, state.values, nxt.values, {"location": {c: i for i, c in enumerate("abcd")}})
        assert not nxt.values["wave"], "a lazy controller does no spurious action"
        visited.add(nxt.values["location"])
        state = nxt
    assert {"a", "d"} <= visited


def test_lazy_choice_keeps_location_when_goal_is_met():
    spec = corridor().with_parts(sys_liveness=(Clause(Compare("location", "==", "a"), text="stay home"),))
    strategy = synthesize(spec).strategy
    state = strategy.initial({"door_open": True})
    for _ in range(5):
        state = strategy.successor(state, {"door_open": True})
        assert state.values["location"] == "a"


def test_minterm_masks_agrees_with_pick_iter():
    import dd.cudd as cudd

    rng = random.Random(11)
    bdd = cudd.BDD()
    names = [f"v{i}" for i in range(7)]
    bdd.declare(*names)
    for _ in range(100):
        u = bdd.false
        for _ in range(rng.randint(0, 5)):
            cube = bdd.true
            for n in rng.sample(names, rng.randint(1, 4)):
                cube &= bdd.var(n) if rng.random() < 0.5 else ~bdd.var(n)
            u = (u | cube) if rng.random() < 0.7 else (u & ~cube)
        levels = bdd.var_levels
        want = sorted(sum(1 << levels[k] for k, v in a.items() if v) for a in bdd.pick_iter(u, care_vars=set(names)))
        assert sorted(minterm_masks(bdd, u, len(names))) == want


def test_extraction_limits_stop_early():
    from semplan.synthesis.explicit import TooManyStates
    from semplan.synthesis.families import arbiter

    strategy = synthesize(arbiter(6)).strategy
    with pytest.raises(TooManyStates):
        extract_explicit(strategy, max_states=10)
    with pytest.raises(TooManyStates):
        extract_explicit(strategy, max_transitions=10)
    assert verify(arbiter(3), extract_explicit(synthesize(arbiter(3)).strategy)).ok


def test_strategy_may_win_by_breaking_an_env_rule_on_next_outputs():
    from semplan.logic.expr import Implies

    e, s = Var("e"), Var("s")
    spec = GR1Spec(variables=(Variable("e", "env"), Variable("s", "sys")),
                   env_safety=(Clause(Implies(s, Var("s", True))),), sys_safety=(Clause(Not(e)),))
    strategy = synthesize(spec).strategy
    start = strategy.initial({"e": True})
    assert start is not None and start.values["s"] is True
    answer = strategy.successor(start, {"e": False})
    assert answer is not None and answer.values["s"] is False  # s -> s' broken: the environment lost


def test_initial_keeps_the_outputs_it_is_given():
    """Robotics semantics: the world fixes the whole start; the strategy must start there."""
    from semplan.logic.gr1 import GR1Spec, Variable
    from semplan.synthesis.solver import synthesize

    spec = GR1Spec(variables=(Variable("e", "env"), Variable("s", "sys")))
    strategy = synthesize(spec, "robotics", counterstrategy=False).strategy
    assert strategy.initial({"e": True, "s": True}).values == {"e": True, "s": True}
    assert strategy.initial({"e": True, "s": False}).values == {"e": True, "s": False}
