"""Random small GR(1) specs: the symbolic solver agrees with the explicit reference of tests/reference_gr1.py.

Hypothesis runs derandomized with a bounded number of examples, so every run
(and CI) sees the same specs. Each spec has 1-3 environment and 1-3 system
booleans and sometimes one small enumeration or integer variable (three
values, so the bit-blaster must add a domain clause); every part may be empty.
"""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from reference_gr1 import (
    ExplicitGame,
    assert_same_winning_region,
    controller_problems,
    domain_values,
    play_problems,
    reference_realizable,
)

from semplan.diagnosis.rules import RuleGame
from semplan.logic.expr import COMPARE_OPS, FALSE, TRUE, And, Compare, Iff, Implies, Not, Or, Var, Xor
from semplan.logic.gr1 import PARTS, Clause, EnumDomain, GR1Spec, IntDomain, Variable
from semplan.synthesis.explicit import extract_explicit
from semplan.synthesis.solver import SEMANTICS, Solver, check_realizable, synthesize
from semplan.synthesis.verifier import verify

CROSSCHECK = settings(
    derandomize=True,
    max_examples=150,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)

#: domains of the optional finite-domain variable; three values each, so one bit pattern is unused
EXTRA_DOMAINS = (EnumDomain(("red", "green", "blue")), IntDomain(0, 2), IntDomain(-1, 1))


@st.composite
def variable_sets(draw) -> tuple[Variable, ...]:
    env = [Variable(f"e{i}", "env") for i in range(draw(st.integers(1, 3)))]
    sys = [Variable(f"s{i}", "sys") for i in range(draw(st.integers(1, 3)))]
    if draw(st.booleans()) and len(env) + len(sys) <= 5:
        owner = draw(st.sampled_from(["env", "sys"]))
        extra = Variable("k", owner, draw(st.sampled_from(EXTRA_DOMAINS)))
        (env if owner == "env" else sys).append(extra)
    return tuple(env + sys)


def leaf_strategy(variables: list[Variable], primed: bool):
    """Leaves about ``variables`` now or (``primed``) in the next state."""
    options = []
    for v in variables:
        if v.is_bool:
            options.append(st.just(Var(v.name, primed)))
        else:
            options.append(st.builds(Compare, st.just(v.name), st.sampled_from(COMPARE_OPS),
                                     st.sampled_from(domain_values(v)), st.just(primed)))
    return options


def formulas(now: list[Variable], later: list[Variable], size: int = 5):
    """Formulas whose unprimed leaves range over ``now`` and primed leaves over ``later``."""
    leaves = st.one_of(*leaf_strategy(now, False), *leaf_strategy(later, True), st.sampled_from([TRUE, FALSE]))

    def extend(sub):
        pair = st.tuples(sub, sub)
        return st.one_of(
            st.builds(Not, sub),
            st.builds(And, st.lists(sub, min_size=2, max_size=3).map(tuple)),
            st.builds(Or, st.lists(sub, min_size=2, max_size=3).map(tuple)),
            pair.map(lambda p: Implies(*p)),
            pair.map(lambda p: Iff(*p)),
            pair.map(lambda p: Xor(*p)),
        )

    return st.recursive(leaves, extend, max_leaves=size)


def clauses(now, later, most=2, trigger=None, response=None, size=5):
    """Up to ``most`` clauses: free formulas, or (given ``trigger`` and ``response``, as
    ``(now, later)`` pairs) rules ``trigger -> response`` in the shape specs are written in."""
    formula = formulas(now, later, size)
    if trigger is not None:
        rule = st.builds(Implies, formulas(*trigger, size=2), formulas(*response, size=2))
        formula = st.one_of(formula, rule)
    return st.lists(formula, max_size=most).map(lambda fs: tuple(Clause(f) for f in fs))


@st.composite
def specs(draw, env_reads_next_outputs: bool = True) -> GR1Spec:
    """A random spec; its environment safety may read the next outputs (slugs allows it) when asked."""
    variables = draw(variable_sets())
    every = list(variables)
    inputs = [v for v in variables if v.owner == "env"]
    outputs = [v for v in variables if v.owner == "sys"]
    env_next = every if env_reads_next_outputs and draw(st.integers(0, 3)) == 0 else inputs
    live_next = every if draw(st.integers(0, 2)) else []
    return GR1Spec(
        variables=variables,
        env_init=draw(clauses(inputs, [])),
        sys_init=draw(clauses(every, [])),
        env_safety=draw(clauses(every, env_next, trigger=(every, []), response=([], inputs))),
        sys_safety=draw(clauses(every, every, trigger=(every, inputs), response=([], outputs))),
        env_liveness=draw(clauses(every, live_next, size=2)),
        sys_liveness=draw(clauses(every, live_next, size=2)),
        name="random",
    )


@CROSSCHECK
@given(specs())
def test_verdict_matches_reference(spec):
    game = ExplicitGame(spec)
    winning = game.winning()
    for semantics in SEMANTICS:
        expected = game.initial_ok(winning, semantics)
        result = synthesize(spec, semantics, counterstrategy=False)
        assert result.realizable == expected, f"{semantics}: solver says {result.realizable}, reference {expected}"
        assert check_realizable(spec, semantics).realizable == expected, f"{semantics}: early-stopping check differs"


@CROSSCHECK
@given(specs())
def test_winning_states_match_reference(spec):
    """The whole winning region, not only the verdict: a far finer comparison of the fixpoints."""
    assert_same_winning_region(ExplicitGame(spec), Solver(spec))


@settings(CROSSCHECK, max_examples=80)
@given(specs(env_reads_next_outputs=False))
def test_extracted_controller_is_correct(spec):
    game = ExplicitGame(spec)
    for semantics in SEMANTICS:
        result = synthesize(spec, semantics, counterstrategy=False)
        if not result.realizable:
            continue
        for minimize in (False, True):
            controller = extract_explicit(result.strategy, minimize=minimize)
            report = verify(spec, controller, semantics)
            assert report.ok, f"{semantics}, minimize={minimize}: verifier rejects the controller: {report.failures}"
            assert controller_problems(game, controller, semantics) == []


@settings(CROSSCHECK, max_examples=60)
@given(specs(), st.randoms(use_true_random=False))
def test_symbolic_strategy_plays_safely(spec, rng):
    """The executor steps the symbolic strategy itself; random allowed inputs must never make it lose."""
    game = ExplicitGame(spec)
    for semantics in SEMANTICS:
        result = synthesize(spec, semantics, counterstrategy=False)
        if result.realizable:
            assert play_problems(game, result.strategy, semantics, rng) == []


@settings(CROSSCHECK, max_examples=60)
@given(specs(), st.sampled_from(SEMANTICS), st.data())
def test_sub_spec_verdicts_on_one_manager(spec, semantics, data):
    """Diagnosis asks one BDD manager about many sub-specs in turn; each answer must be the reference's."""
    game = RuleGame(spec, semantics)
    refs = [(part, i) for part in PARTS for i in range(len(spec.part(part)))]
    for _ in range(3):
        dropped = data.draw(st.sets(st.sampled_from(refs)) if refs else st.just(set()))
        goals_false = data.draw(st.booleans())
        kept = {part: tuple(c for i, c in enumerate(spec.part(part)) if (part, i) not in dropped) for part in PARTS}
        if goals_false:
            kept["sys_liveness"] = (Clause(FALSE),)
        expected = reference_realizable(spec.with_parts(**kept), semantics)
        assert game.realizable(dropped, goals_false) == expected, f"dropped {sorted(dropped)}, goals false: {goals_false}"
