"""The verifier and the synthesizer cross-check each other on random small boolean specs
(seeded): every synthesized controller is accepted and loses that property when a transition
is dropped, and a random controller the verifier accepts exists only for a realizable spec."""

from __future__ import annotations

import itertools
import random

import pytest

from semplan.logic.expr import And, Expr, Iff, Implies, Not, Or, Var, evaluate
from semplan.logic.gr1 import PARTS, Clause, GR1Spec, Variable
from semplan.logic.slugsin import VISIBLE
from semplan.synthesis.controller import ControllerState, ExplicitController
from semplan.synthesis.verifier import verify

explicit = pytest.importorskip("semplan.synthesis.explicit", reason="the explicit controller extraction is not there yet")
solver = pytest.importorskip("semplan.synthesis.solver", reason="the solver is not there yet")

OWNERS = {"a": "env", "b": "env", "c": "sys", "d": "sys"}
INPUTS, OUTPUTS = ["a", "b"], ["c", "d"]


def random_formula(rng: random.Random, part: str, depth: int) -> Expr:
    leaves = [(n, p) for n in OWNERS for p in (False, True) if (OWNERS[n], p) in VISIBLE[part]]
    if depth == 0 or rng.random() < 0.3:
        leaf = Var(*rng.choice(leaves))
        return leaf if rng.random() < 0.8 else Not(leaf)
    left, right = random_formula(rng, part, depth - 1), random_formula(rng, part, depth - 1)
    return rng.choice([And((left, right)), Or((left, right)), Implies(left, right), Iff(left, right)])


def random_spec(seed: int, depth: int) -> GR1Spec:
    rng = random.Random(seed)
    parts = {
        part: tuple(Clause(random_formula(rng, part, depth), None, f"{part} {i}") for i in range(rng.randint(0, 2)))
        for part in PARTS
    }
    return GR1Spec(variables=tuple(Variable(n, o) for n, o in OWNERS.items()), name=f"random{seed}", **parts)


@pytest.mark.parametrize("semantics", ["default", "robotics"])
def test_synthesized_controllers_of_random_specs_are_accepted(semantics):
    realizable = 0
    for seed in range(60):
        spec = random_spec(seed, depth=3)
        result = solver.synthesize(spec, semantics=semantics, counterstrategy=False)
        if not result.realizable:
            continue
        realizable += 1
        controller = explicit.extract_explicit(result.strategy)
        report = verify(spec, controller)
        assert report.ok, (seed, report.failures)
        with_moves = [s.id for s in controller.states if controller.transitions.get(s.id)]
        if with_moves:
            sid = random.Random(seed).choice(with_moves)
            dropped = {**controller.transitions, sid: controller.transitions[sid][1:]}
            mutant = ExplicitController(spec, controller.states, controller.initial_ids, semantics=semantics,
                                        transitions=dropped)
            assert not verify(spec, mutant).ok, seed
    assert realizable >= 15  # the sample is not degenerate


def random_controller(spec: GR1Spec, rng: random.Random) -> ExplicitController:
    """All 16 states; each answers every input the assumptions allow with random outputs."""
    combos = list(itertools.product([False, True], repeat=4))
    index = {v: i for i, v in enumerate(combos)}
    states = [ControllerState(i, dict(zip(OWNERS, v))) for i, v in enumerate(combos)]

    def answer(a: bool, b: bool) -> int:
        return index[(a, b, rng.random() < 0.5, rng.random() < 0.5)]

    successors = {}
    for s in states:
        allowed = [
            (a, b) for a, b in itertools.product([False, True], repeat=2)
            if all(evaluate(c.formula, s.values, {**s.values, "a": a, "b": b}) for c in spec.env_safety)
        ]
        successors[s.id] = [answer(a, b) for a, b in allowed]
    initial = [answer(a, b) for a, b in itertools.product([False, True], repeat=2)]
    return ExplicitController(spec, states, initial, successors, "default")


def test_accepted_random_controllers_exist_only_for_realizable_specs():
    accepted = 0
    for seed in range(300):
        spec = random_spec(seed, depth=2)
        report = verify(spec, random_controller(spec, random.Random(seed)))
        if report.ok:
            accepted += 1
            assert solver.synthesize(spec, counterstrategy=False).realizable, seed
    assert accepted >= 5  # some random controllers do pass, so the implication is exercised
