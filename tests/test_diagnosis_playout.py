"""The play-out is a real play: every step checked against the clauses with explicit evaluation.

The environment's strategy runs on BDDs; here each state and answer is
evaluated with ``semplan.logic.expr.evaluate`` on the spec's own formulas, the
loop must keep every environment assumption and miss the blocked goal, and a
"stuck" robot must have no move at all (all outputs enumerated).
"""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest

from semplan.diagnosis.core import classify, unrealizable_core
from semplan.diagnosis.playout import play
from semplan.diagnosis.rules import ROBOT_PARTS, RuleGame, drop_all_but, user_rules
from semplan.logic.expr import evaluate
from semplan.logic.gr1 import BoolDomain, EnumDomain, GR1Spec
from semplan.logic.slugsin import read_slugsin
from semplan.spec import compile_file

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT.parent / "shared" / "bench" / "slugs-examples"
SPEC_FILES = sorted(str(p) for p in (ROOT / "specs").glob("unrealizable-*.spec"))
SLUGS_FILES = ["unrealizable1.slugsin", "baby_network.slugsin", "converted/unrealizable_waiter.slugsin",
               "example_outermost_fixed_point_unrealizability.slugsin",
               "converted/specification_debugging_examples__abstract_counterstrategy_example.slugsin",
               "converted/specification_debugging_examples__section_3_2_errorneous_spec.slugsin"]


def domain_values(v):
    if isinstance(v.domain, BoolDomain):
        return [False, True]
    if isinstance(v.domain, EnumDomain):
        return list(v.domain.values)
    return list(range(v.domain.low, v.domain.high + 1))


def order_of(spec: GR1Spec) -> dict:
    return {v.name: {x: i for i, x in enumerate(v.domain.values)} for v in spec.variables
            if isinstance(v.domain, EnumDomain)}


def holds(clauses, now, nxt, order) -> bool:
    return all(evaluate(c.formula, now, nxt, order) for c in clauses)


def outputs_of(spec: GR1Spec):
    outputs = spec.outputs
    for values in itertools.product(*(domain_values(v) for v in outputs)):
        yield dict(zip((v.name for v in outputs), values))


def check_play(spec: GR1Spec):
    game = RuleGame(spec)
    failure = classify(spec, game=game)
    core = unrealizable_core(spec, game=game)
    dropped = set(drop_all_but(user_rules(spec, ROBOT_PARTS), core.rules))
    kept = {part: [c for i, c in enumerate(spec.part(part)) if (part, i) not in dropped]
            for part in ("env_init", "sys_init", "env_safety", "sys_safety", "env_liveness", "sys_liveness")}
    p = play(game, failure, sorted(dropped))
    order = order_of(spec)
    if p.end == "initial":
        start = p.answers[0]
        assert any(holds(kept["env_init"], {**start, **out}, None, order) for out in outputs_of(spec))
        assert not any(holds(kept["env_init"] + kept["sys_init"], {**start, **out}, None, order)
                       for out in outputs_of(spec))
        return p
    assert holds(kept["env_init"] + kept["sys_init"], p.states[0], None, order)
    inputs = [v.name for v in spec.inputs]
    for k in range(len(p.states) - 1):
        now, nxt = p.states[k], p.states[k + 1]
        assert {n: nxt[n] for n in inputs} == p.answers[k]
        assert holds(kept["env_safety"] + kept["sys_safety"], now, nxt, order), f"step {k} breaks a rule"
    for k, blocked in enumerate(p.blocked):
        if blocked is None or k + 1 >= len(p.states):
            continue
        helping = {**p.answers[k], **dict(blocked.wanted)}
        assert helping != p.answers[k]
        assert holds(kept["env_safety"], p.states[k], {**p.states[k + 1], **helping}, order), \
            "the answer that would have helped must be one the environment may give"
    check_lines(spec, p)
    if failure.kind == "goal":
        assert p.end != "stuck", "a robot that could stay safe must not be shown stuck"
    if p.end == "stuck":
        now, answer = p.states[-1], p.answers[-1]
        moves = [{**answer, **out} for out in outputs_of(spec)]
        assert any(holds(kept["env_safety"], now, m, order) for m in moves), "the answer must be allowed"
        assert not any(holds(kept["env_safety"] + kept["sys_safety"], now, m, order) for m in moves)
    if p.end == "loop":
        assert p.states[-1] == p.states[p.loop_start]
        loop = list(zip(p.states[p.loop_start:-1], p.states[p.loop_start + 1:]))
        for assumption in kept["env_liveness"]:
            assert any(evaluate(assumption.formula, a, b, order) for a, b in loop), "the environment must stay fair"
        if p.goal is not None:
            goal = spec.sys_liveness[p.goal]
            assert not any(evaluate(goal.formula, a, b, order) for a, b in loop), "the loop must miss the goal"
    return p


def check_lines(spec: GR1Spec, p) -> None:
    """Step 0 names every variable (but actions not taken); each later step exactly the variables that changed."""
    lines = [line for line in p.lines(spec) if line.startswith("step ")]

    def named(line: str) -> list[str]:
        """``environment: a, b; robot: c`` -> [a, b, c]."""
        return [] if line == "no change" else [
            word for part in line.split("; ") for word in part.split(": ", 1)[-1].split(", ")]

    first = p.states[0]
    assert len(named(lines[0].split(": ", 1)[1])) == sum(
        1 for v in spec.variables if not (v.role == "action" and not first[v.name]))
    for k in range(1, len(p.states)):
        changed = [v for v in spec.variables if p.states[k][v.name] != p.states[k - 1][v.name]]
        assert len(named(lines[k].split(": ", 1)[1])) == len(changed), lines[k]


@pytest.mark.parametrize("path", SPEC_FILES, ids=lambda p: Path(p).name)
def test_play_out_of_example_specs(path):
    p = check_play(compile_file(path))
    assert p.end in {"initial", "stuck", "loop"}


@pytest.mark.parametrize("name", SLUGS_FILES)
def test_play_out_of_slugs_examples(name):
    if not BENCH.is_dir():
        pytest.skip(f"benchmark data {BENCH} is absent")
    check_play(read_slugsin(str(BENCH / name)))
