"""Hand-picked tricky specs with verdicts reasoned out by hand, for the reference and the symbolic solver.

Each case states its expected verdict under the default and the robotics
initial-condition semantics and why. Both solvers must agree with the hand
verdict, and when the spec is realizable the extracted controller must pass
the verifier and the reference's own controller check. The small slugs
benchmarks (../shared/bench) check the reference against slugs' verdicts.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import pytest
from reference_gr1 import ExplicitGame, controller_problems

from semplan.logic.expr import FALSE, TRUE, And, Compare, Expr, Iff, Implies, Not, Or, Var, Xor, variables_of
from semplan.logic.gr1 import Clause, EnumDomain, GR1Spec, IntDomain, Variable
from semplan.logic.slugsin import read_slugsin
from semplan.synthesis.explicit import extract_explicit
from semplan.synthesis.solver import SEMANTICS, synthesize
from semplan.synthesis.verifier import verify

BENCH = Path(__file__).resolve().parents[1].parent / "shared" / "bench"
#: benchmarks small enough for the explicit reference (state count 2^bits, transitions its square)
BENCH_MAX_BITS = 8

E, S = Variable("e", "env"), Variable("s", "sys")
e, s = Var("e"), Var("s")
e1, s1 = Var("e", True), Var("s", True)
COLOUR = Variable("c", "env", EnumDomain(("red", "green", "blue")))
LEVEL = Variable("k", "sys", IntDomain(-1, 1))
COUNT = Variable("n", "sys", IntDomain(0, 2))
#: from a state with e and s the only winning answer breaks the environment's rule "s -> s'"
ESCAPE_ONLY = GR1Spec(variables=(E, S), env_safety=(Clause(Implies(s, s1)),), sys_safety=(Clause(Not(e)),),
                      name="winning only by breaking the environment's rule")
ENV_RULE_ON_ROBOT = GR1Spec(variables=(E, S), env_safety=(Clause(s1),), name="env rule on the robot's next move")
MONOTONE_COLOUR = (
    Implies(Compare("c", "==", "green"), Compare("c", ">=", "green", True)),
    Implies(Compare("c", "==", "blue"), Compare("c", "==", "blue", True)),
)


def spec(name: str, variables=(E, S), **parts: tuple[Expr, ...]) -> GR1Spec:
    return GR1Spec(variables=tuple(variables), name=name,
                   **{part: tuple(Clause(f) for f in formulas) for part, formulas in parts.items()})


@dataclass(frozen=True)
class Case:
    spec: GR1Spec
    default: bool
    robotics: bool

    def expected(self, semantics: str) -> bool:
        return self.default if semantics == "default" else self.robotics


CASES = [
    # Nothing is asked of anyone: every play satisfies GF true on both sides.
    Case(spec("empty"), True, True),
    # The environment cannot start at all, so the implication holds whatever the system does,
    # even a system that can never move.
    Case(spec("env init false", env_init=(FALSE,), sys_safety=(FALSE,)), True, True),
    # Default: every input must be completed by outputs allowed by sys_init; none are. Robotics:
    # no state is allowed by both initial conditions, so "all of them are winning" holds vacuously.
    Case(spec("sys init false", sys_init=(FALSE,)), False, True),
    # The environment always has a move and the system never has an answer: every state is losing.
    Case(spec("sys safety false", sys_safety=(FALSE,)), False, False),
    # The environment has no move at all, so it breaks its safety in the first step and the system
    # wins although its own safety and goal are false.
    Case(spec("vacuous env safety", env_safety=(FALSE,), sys_safety=(FALSE,), sys_liveness=(FALSE,)), True, True),
    # GF false can never hold for the environment, so any safe play wins; here every play is safe.
    Case(spec("vacuous env liveness", env_liveness=(FALSE,), sys_liveness=(FALSE,)), True, True),
    # A goal that is false, against an environment that promises nothing.
    Case(spec("goal false", sys_liveness=(FALSE,)), False, False),
    # The environment may move only while e is false, and then only into e: after at most one
    # move it is stuck, so the system (which only has to answer that move) wins despite GF false.
    Case(spec("deadlocking env", env_safety=(Not(e), e1), sys_liveness=(FALSE,)), True, True),
    # With only "move while e is false" the environment keeps e false and never gets stuck.
    Case(spec("env that could deadlock but need not", env_safety=(Not(e),), sys_liveness=(FALSE,)), False, False),
    # The environment must flip e every step, so e holds every other step: GF e is free.
    Case(spec("env must move", env_safety=(Xor(e, e1),), sys_liveness=(e,)), True, True),
    # ... without that rule the environment keeps e false forever.
    Case(spec("env may idle", sys_liveness=(e,)), False, False),
    # Safety only, no liveness: the system copies the next input, which it sees before it answers.
    Case(spec("copy the next input", sys_safety=(Iff(s1, e1),)), True, True),
    # A goal on the transition (s changes) is met by flipping s every step.
    Case(spec("next-state goal", sys_liveness=(Xor(s, s1),)), True, True),
    # If s must copy e, s changes only when e does, and the environment may keep e constant.
    Case(spec("next-state goal, copy", sys_safety=(Iff(s1, e1),), sys_liveness=(Xor(s, s1),)), False, False),
    # ... unless the environment promises that e changes infinitely often (a next-state assumption).
    Case(spec("next-state goal and assumption", sys_safety=(Iff(s1, e1),), env_liveness=(Xor(e, e1),),
              sys_liveness=(Xor(s, s1),)), True, True),
    # Two alternating goals s and !s under copying: met only if the environment alternates too.
    Case(spec("two goals, copy", sys_safety=(Iff(s1, e1),), sys_liveness=(s, Not(s))), False, False),
    Case(spec("two goals, two assumptions", sys_safety=(Iff(s1, e1),), env_liveness=(e, Not(e)),
              sys_liveness=(s, Not(s))), True, True),
    # Safety on the current state only: a state with s false has no allowed move. Default: the
    # system starts with s true. Robotics: a start with s false is allowed and losing.
    Case(spec("current-state safety", sys_safety=(s,)), True, False),
    # The initial guarantee forces s, but the current-state rule wants s exactly when e: the
    # start with e false is allowed by both initial conditions and has no move, in both semantics.
    Case(spec("initial guarantee against safety", sys_init=(s,), sys_safety=(Iff(s, e),)), False, False),
    # Only e false may start; the rule e -> s then only binds from the next state on, where the
    # system (seeing e') sets s' accordingly.
    Case(spec("init picks the inputs", env_init=(Not(e),), sys_init=(Not(s),), sys_safety=(Implies(e, s),)),
         True, True),
    # Environment safety that reads the system's next move (slugs allows it): e' only together with
    # s', but the system never sets s'. The environment must give e eventually (its liveness); when
    # it does, the system's answer s' false breaks the environment's safety, which wins that step.
    Case(spec("env safety reads next outputs", env_safety=(Implies(e1, s1),), sys_safety=(Not(s1),),
              env_liveness=(e,), sys_liveness=(e,)), True, True),
    # The environment's only rule is about the robot's next move; the robot keeps it by setting s.
    Case(ENV_RULE_ON_ROBOT, True, True),
    # A state with e true has no move keeping the rule !e, so the system must start with s and
    # then answer s' false, which breaks the environment's rule s -> s' and wins. Default: the
    # system picks s. Robotics: the start (e, !s) is allowed and losing.
    Case(ESCAPE_ONLY, True, False),
    # A three-value enumeration the environment only moves up, in declaration order
    # (red < green < blue); the system must report blue and see the report infinitely often.
    # With no promise the environment stays red forever.
    Case(spec("enum order, no promise", (COLOUR, S), env_safety=MONOTONE_COLOUR,
              sys_safety=(Iff(s1, Compare("c", "==", "blue", True)),), sys_liveness=(s,)), False, False),
    # Promised to be blue infinitely often, it stays blue once it is, so s holds from then on.
    Case(spec("enum order, promise", (COLOUR, S), env_safety=MONOTONE_COLOUR,
              sys_safety=(Iff(s1, Compare("c", "==", "blue", True)),),
              env_liveness=(Compare("c", ">", "green"),), sys_liveness=(s,)), True, True),
    # Three values need two bits; the fourth code must stay unused. The goal holds for every
    # value of c, so it is met unless the environment could pick a code outside the domain.
    Case(spec("env domain guard", (COLOUR, S), sys_liveness=(Or((Compare("c", "==", "red"),
              Compare("c", "==", "green"), Compare("c", "==", "blue"))),)), True, True),
    # Dually, the system cannot escape to the unused code of n: no value of n' meets the rule.
    Case(spec("sys domain guard", (E, COUNT), sys_safety=(And((Compare("n", "!=", 0, True), Compare("n", "!=", 1, True),
              Compare("n", "!=", 2, True))),)), False, False),
    # Negative integers: k' < 0 forces k' = -1, so the goal k >= 0 is out of reach after one step
    # and k <= -1 is met from the second step on.
    Case(spec("negative range, goal missed", (E, LEVEL), sys_safety=(Compare("k", "<", 0, True),),
              sys_liveness=(Compare("k", ">=", 0),)), False, False),
    Case(spec("negative range, goal met", (E, LEVEL), sys_safety=(Compare("k", "<", 0, True),),
              sys_liveness=(Compare("k", "<=", -1),)), True, True),
    # Constants and tautologies everywhere still mean "no constraint".
    Case(spec("constant true parts", env_init=(TRUE,), sys_init=(TRUE,), env_safety=(TRUE,), sys_safety=(TRUE,),
              env_liveness=(TRUE,), sys_liveness=(Or((s, Not(s))),)), True, True),
]


def reads_next_outputs(spec: GR1Spec) -> bool:
    outputs = {v.name for v in spec.outputs}
    return any(primed and name in outputs for c in spec.env_safety for name, primed in variables_of(c.formula))


@pytest.mark.parametrize("semantics", SEMANTICS)
@pytest.mark.parametrize("case", CASES, ids=[c.spec.name for c in CASES])
def test_hand_verdicts(case, semantics):
    game = ExplicitGame(case.spec)
    assert game.initial_ok(game.winning(), semantics) == case.expected(semantics), "reference disagrees"
    result = synthesize(case.spec, semantics, counterstrategy=False)
    assert result.realizable == case.expected(semantics), "symbolic solver disagrees"
    if not result.realizable or reads_next_outputs(case.spec):
        return  # the verifier refuses environment rules about the robot's next move
    controller = extract_explicit(result.strategy)
    report = verify(case.spec, controller, semantics)
    assert report.ok, report.failures
    assert controller_problems(game, controller, semantics) == []


@pytest.mark.parametrize("semantics", SEMANTICS)
def test_controller_answers_when_env_safety_reads_next_outputs(semantics):
    """Every input the environment may give gets an answer, though the lazy choice s' false breaks its rule.

    (Found by this cross-check; fixed in the strategy and extraction.)
    """
    game = ExplicitGame(ENV_RULE_ON_ROBOT)
    controller = extract_explicit(synthesize(ENV_RULE_ON_ROBOT, semantics, counterstrategy=False).strategy)
    assert controller_problems(game, controller, semantics) == []


def test_strategy_answers_when_winning_needs_breaking_env_rule():
    """From a state won only by breaking the environment's rule the strategy still answers.

    (Found by this cross-check: successor used to return None here, which the
    executor reads as a broken assumption.)
    """
    strategy = synthesize(ESCAPE_ONLY, "default", counterstrategy=False).strategy
    start = strategy.initial({"e": True})
    assert start is not None and start.values["s"] is True
    assert strategy.successor(start, {"e": False}) is not None


def small_benchmarks() -> list:
    table = BENCH / "slugs-examples" / "VERDICTS.tsv"
    if not table.is_file():
        return [pytest.param(None, None, None, marks=pytest.mark.skip(reason=f"benchmark data {table} is absent"))]
    params = []
    with table.open(encoding="utf-8") as fh:
        for row in csv.DictReader(fh, delimiter="\t"):
            flags = row["slugs_flags"].split()
            if row["verdict"] not in ("realizable", "unrealizable") or set(flags) - {"--sysInitRoboticsSemantics"}:
                continue
            if int(row["inputs"]) + int(row["outputs"]) > BENCH_MAX_BITS:
                continue
            semantics = "robotics" if flags else "default"
            params.append(pytest.param(row["path"], semantics, row["verdict"] == "realizable",
                                       id=f"{row['path']} {semantics}"))
    return params


@pytest.mark.parametrize(("path", "semantics", "slugs_says"), small_benchmarks())
def test_reference_matches_slugs(path, semantics, slugs_says):
    spec = read_slugsin(str(BENCH / "slugs-examples" / path))
    game = ExplicitGame(spec)
    assert game.initial_ok(game.winning(), semantics) == slugs_says
