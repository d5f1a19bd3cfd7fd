"""Unrealizable cores: each core is unrealizable and loses that property without any one of its rules.

Minimality is checked with fresh solvers on sub-specs built by dropping
clauses, independently of the diagnosis' own cached checks.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from semplan.diagnosis.core import GOAL, INITIAL, SAFETY, classify, unrealizable_core
from semplan.diagnosis.ddmin import minimize
from semplan.diagnosis.rules import ROBOT_PARTS, Rule, RuleGame, user_rules
from semplan.logic.gr1 import PARTS, GR1Spec
from semplan.logic.slugsin import read_slugsin
from semplan.spec import compile_file, compile_text
from semplan.synthesis.solver import Solver

ROOT = Path(__file__).resolve().parents[1]
SPECS = ROOT / "specs"
BENCH = ROOT.parent / "shared" / "bench"

#: file -> (failure kind, lines of the goals named, lines of the core's rules)
EXPECTED = {
    "unrealizable-door.spec": (GOAL, [11], [10, 11]),
    "unrealizable-deadlock.spec": (SAFETY, [], [7, 10, 12]),
    "unrealizable-start.spec": (INITIAL, [], [6, 8]),
    "unrealizable-goals.spec": (GOAL, [10, 11], [9, 10, 11]),
}


def without(spec: GR1Spec, rules: list[Rule]) -> GR1Spec:
    """A copy of ``spec`` lacking the clauses of ``rules``."""
    gone = {ref for rule in rules for ref in rule.clauses}
    return spec.with_parts(**{
        part: tuple(c for i, c in enumerate(spec.part(part)) if (part, i) not in gone) for part in PARTS
    })


def realizable(spec: GR1Spec, semantics: str = "default") -> bool:
    return Solver(spec, semantics).solve(strategy=False).realizable


def assert_minimal_core(spec: GR1Spec, semantics: str = "default") -> list[Rule]:
    core = unrealizable_core(spec, semantics)
    others = [r for r in user_rules(spec, ROBOT_PARTS) if r not in core.rules]
    only_core = without(spec, others)
    assert not realizable(only_core, semantics), "the core alone must be unrealizable"
    for rule in core.rules:
        assert realizable(without(spec, others + [rule]), semantics), f"dropping {rule.text!r} must make it realizable"
    assert core.checks >= 1 and core.candidates == len(others) + len(core.rules)
    return core.rules


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_core_of_example_specs(name):
    spec = compile_file(str(SPECS / name))
    kind, goal_lines, core_lines = EXPECTED[name]
    failure = classify(spec)
    assert failure.kind == kind
    assert [g.clause.origin.line for g in failure.goals] == goal_lines
    rules = assert_minimal_core(spec)
    assert [r.origin.line for r in rules] == core_lines
    assert all(Path(r.origin.file).name == name for r in rules)


def test_world_clauses_are_not_rules():
    spec = compile_file(str(SPECS / "unrealizable-door.spec"))
    texts = [r.text for r in user_rules(spec, ROBOT_PARTS)]
    assert texts == ["the robot starts in kitchen", "if person_in_hall then next not in kitchen",
                     "visit kitchen", "visit bedroom"]
    # the door and region declarations generate movement clauses that point at them
    generated = [c for c in spec.sys_safety if c.text.startswith(("movement", "door"))]
    assert generated and all(c.origin is not None for c in generated)


def test_a_rule_with_two_clauses_is_kept_or_dropped_whole():
    spec = compile_file(str(SPECS / "unrealizable-deadlock.spec"))
    rule = next(r for r in user_rules(spec, ROBOT_PARTS) if r.text == "if alarm then not in kitchen")
    assert [part for part, _ in rule.clauses] == ["sys_init", "sys_safety"]


def test_realizable_spec_has_no_core(tmp_path):
    path = tmp_path / "fine.spec"
    path.write_text("regions kitchen, hall\nkitchen connects to hall\nvisit hall\nvisit kitchen\n")
    spec = compile_file(str(path))
    with pytest.raises(ValueError):
        unrealizable_core(spec)
    with pytest.raises(ValueError):
        classify(spec)


def bench_unrealizable() -> list:
    table = BENCH / "slugs-examples" / "VERDICTS.tsv"
    if not table.is_file():
        return [pytest.param(None, marks=pytest.mark.skip(reason=f"benchmark data {table} is absent"))]
    rows = [line.split("\t") for line in table.read_text().splitlines()[1:]]
    return [r[0] for r in rows if r[2] == "unrealizable" and not r[1] and float(r[3]) < 0.1]


@pytest.mark.parametrize("name", bench_unrealizable())
def test_core_of_slugs_examples(name):
    spec = read_slugsin(str(BENCH / "slugs-examples" / name))
    rules = assert_minimal_core(spec)
    assert all(r.origin.file.endswith(name) for r in rules)


@settings(max_examples=60, deadline=None)
@given(
    st.integers(min_value=1, max_value=12).flatmap(
        lambda n: st.tuples(st.just(n), st.lists(st.sets(st.integers(0, n - 1), min_size=1, max_size=4),
                                                 min_size=1, max_size=4))
    )
)
def test_minimize_finds_a_one_minimal_failing_set(case):
    n, culprits = case
    culprits = [c for c in culprits if max(c) < n] or [{0}]

    def fails(subset):
        return any(c <= set(subset) for c in culprits)

    found = minimize(list(range(n)), fails)
    assert fails(found)
    assert found == sorted(found)
    for k in range(len(found)):
        assert not fails(found[:k] + found[k + 1:])
    assert any(set(found) == c for c in culprits if not any(o < c for o in culprits))


def test_unsaved_text_decides_which_clauses_are_rules(tmp_path):
    """An editor compiles a buffer that differs from the file on disk; its text must be used."""
    path = tmp_path / "edited.spec"
    path.write_text("regions kitchen, hall\nkitchen connects to hall\nvisit hall\n")
    buffer = ("regions kitchen, hall\ndoor d between kitchen and hall\nsensor s\n"
              "the robot starts in kitchen\nif s then next not in hall\nvisit hall\nvisit kitchen\n")
    spec = compile_text(buffer, str(path))
    rules = user_rules(spec, ROBOT_PARTS, sources={str(path): buffer})
    assert [r.origin.line for r in rules] == [4, 5, 6, 7]
    core = unrealizable_core(spec, game=RuleGame(spec, sources={str(path): buffer}))
    assert [r.origin.line for r in core.rules] == [6, 7]
