"""The two initial-condition semantics differ exactly where the system would pick its first outputs."""

from __future__ import annotations

from semplan.logic.expr import Iff, Not, Var
from semplan.logic.gr1 import Clause, GR1Spec, Variable
from semplan.synthesis.explicit import extract_explicit
from semplan.synthesis.solver import Solver, synthesize

LATCH = GR1Spec(
    variables=(Variable("e", "env"), Variable("s", "sys")),
    sys_safety=(Clause(Iff(Var("s"), Var("s", True)), text="s never changes"),),
    sys_liveness=(Clause(Var("s"), text="s"),),
    name="latch",
)


def test_default_lets_the_system_choose_its_start():
    result = synthesize(LATCH, "default")
    assert result.realizable and result.semantics == "default"
    controller = extract_explicit(result.strategy)
    assert all(controller.state(i).values["s"] for i in controller.initial_ids)
    assert "e" not in controller.state(controller.initial_ids[0]).values  # nothing reads e: one start for both values
    assert {controller.initial({"e": e}).values["e"] for e in (False, True)} == {False, True}


def test_robotics_requires_every_allowed_start_to_win():
    result = synthesize(LATCH, "robotics")
    assert not result.realizable and result.semantics == "robotics"
    fixed = LATCH.with_parts(sys_init=(Clause(Var("s")),))
    result = synthesize(fixed, "robotics")
    assert result.realizable
    assert len(extract_explicit(result.strategy).concrete().initial_ids) == 2  # both values of e


def test_early_stop_and_full_fixpoint_agree():
    for spec in (LATCH, LATCH.with_parts(sys_init=(Clause(Not(Var("s"))),))):
        for semantics in ("default", "robotics"):
            solver = Solver(spec, semantics)
            quick = solver.solve(strategy=False).realizable
            assert quick == solver.solve(strategy=True).realizable == solver.realizable()
