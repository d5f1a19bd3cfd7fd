"""Bit-blasting: bit names, comparator circuits against the plain comparison, domain clauses."""

from __future__ import annotations

import itertools

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from semplan.errors import SemplanError, SourceSpan
from semplan.logic.bitblast import bitblast
from semplan.logic.expr import COMPARE_OPS, And, Compare, Var, evaluate, walk
from semplan.logic.gr1 import BoolDomain, Clause, EnumDomain, GR1Spec, IntDomain, Variable

HERE = SourceSpan("t.spec", 3, 5)


def spec_with(variable: Variable, **parts) -> GR1Spec:
    return GR1Spec(variables=(variable, Variable("b", "env")), **parts)


def test_bit_names_follow_structuredslugs():
    spec = GR1Spec(
        variables=(
            Variable("b", "env", IntDomain(0, 10)),
            Variable("c", "sys", IntDomain(2, 8)),
            Variable("loc", "sys", EnumDomain(("hall", "kitchen", "bed"))),
            Variable("one", "sys", IntDomain(4, 4)),
            Variable("flag", "env"),
        )
    )
    blasted, enc = bitblast(spec)
    assert enc.bits("b") == ("b@0.0.10", "b@1", "b@2", "b@3")
    assert enc.bits("c") == ("c@0.2.8", "c@1", "c@2")
    assert enc.bits("loc") == ("loc@0.0.2", "loc@1")
    assert enc.bits("one") == ("one@0.4.4",)
    assert enc.bits("flag") == ("flag",)
    assert [v.name for v in blasted.variables] == [
        "b@0.0.10", "b@1", "b@2", "b@3", "c@0.2.8", "c@1", "c@2", "loc@0.0.2", "loc@1", "one@0.4.4", "flag",
    ]
    assert all(v.is_bool for v in blasted.variables)
    assert [v.owner for v in blasted.variables] == ["env"] * 4 + ["sys"] * 6 + ["env"]


def test_encode_decode_round_trip_and_offsets():
    spec = GR1Spec(variables=(Variable("c", "sys", IntDomain(2, 8)), Variable("loc", "sys", EnumDomain(("a", "b", "c")))))
    _, enc = bitblast(spec)
    assert enc.encode({"c": 5}) == {"c@0.2.8": True, "c@1": True, "c@2": False}  # code 3
    for c, loc in itertools.product(range(2, 9), "abc"):
        assert enc.decode(enc.encode({"c": c, "loc": loc})) == {"c": c, "loc": loc}
    # only the inputs, or only one variable, decode on their own
    assert enc.decode(enc.encode({"loc": "c"})) == {"loc": "c"}
    with pytest.raises(ValueError, match="outside its domain"):
        enc.decode({"c@0.2.8": True, "c@1": True, "c@2": True})  # code 7 = value 9
    with pytest.raises(ValueError, match="missing"):
        enc.decode({"c@0.2.8": True})
    with pytest.raises(ValueError, match="not in the domain"):
        enc.encode({"c": 9})
    with pytest.raises(ValueError, match="not in the domain"):
        enc.encode({"loc": "d"})


domains = st.one_of(
    st.tuples(st.integers(-3, 3), st.integers(0, 9)).map(lambda t: IntDomain(t[0], t[0] + t[1])),
    st.integers(1, 9).map(lambda n: EnumDomain(tuple(f"v{i}" for i in range(n)))),
)


def domain_values(domain):
    return list(domain.values) if isinstance(domain, EnumDomain) else list(range(domain.low, domain.high + 1))


@settings(max_examples=150, deadline=None)
@given(domain=domains, op=st.sampled_from(COMPARE_OPS), data=st.data(), primed=st.booleans(), owner=st.sampled_from(["env", "sys"]))
def test_comparator_circuits_agree_with_the_comparison(domain, op, data, primed, owner):
    values = domain_values(domain)
    constant = data.draw(st.sampled_from(values))
    x = Variable("x", owner, domain)
    compare = Compare("x", op, constant, primed)
    blasted, enc = bitblast(spec_with(x, sys_safety=(Clause(compare, HERE, "rule"),)))
    circuit = blasted.sys_safety[0].formula
    order = {"x": {v: i for i, v in enumerate(values)}} if isinstance(domain, EnumDomain) else None
    for value in values:
        state = {**enc.encode({"x": value}), "b": False}
        expected = evaluate(compare, {"x": value, "b": False}, {"x": value, "b": False}, order)
        assert evaluate(circuit, state, state) == expected, (value, op, constant)
    # compact: a chain over the bits, not an enumeration of values
    assert sum(1 for _ in walk(circuit)) <= 3 * len(enc.bits("x")) + 2


@settings(max_examples=60, deadline=None)
@given(domain=domains, owner=st.sampled_from(["env", "sys"]))
def test_domain_clauses_admit_exactly_the_domain(domain, owner):
    x = Variable("x", owner, domain, origin=HERE)
    blasted, enc = bitblast(spec_with(x))
    bits = enc.bits("x")
    init_part, safety_part = ("env_init", "env_safety") if owner == "env" else ("sys_init", "sys_safety")
    if domain.size() == 1 << len(bits):
        assert all(not blasted.part(p) for p in ("env_init", "sys_init", "env_safety", "sys_safety"))
        return
    (init,), (safety,) = blasted.part(init_part), blasted.part(safety_part)
    assert init.text == safety.text == "domain of x" and init.origin == HERE
    for code in range(1 << len(bits)):
        state = {b: bool(code >> i & 1) for i, b in enumerate(bits)}
        assert evaluate(init.formula, state) == (code < domain.size())
        assert evaluate(safety.formula, {}, state) == (code < domain.size())
    other = {"env": ("sys_init", "sys_safety"), "sys": ("env_init", "env_safety")}[owner]
    assert all(not blasted.part(p) for p in other)


def test_clauses_keep_origin_text_and_booleans_stay():
    loc = Variable("loc", "sys", EnumDomain(("hall", "kitchen", "bed")))
    rule = Clause(And((Var("b"), Compare("loc", "==", "bed", True))), HERE, "if b then go to bed")
    untouched = Clause(Var("b", True), SourceSpan("t.spec", 9, 1), "b stays")
    blasted, _ = bitblast(spec_with(loc, sys_safety=(rule,), env_liveness=(untouched,)))
    assert blasted.sys_safety[0].origin == HERE and blasted.sys_safety[0].text == "if b then go to bed"
    assert blasted.env_liveness == (untouched,)
    assert blasted.sys_safety[-1].text == "domain of loc"


def test_boolean_compare_becomes_a_literal():
    spec = GR1Spec(variables=(Variable("b", "env"),), env_init=(Clause(Compare("b", "!=", True)),))
    blasted, _ = bitblast(spec)
    assert evaluate(blasted.env_init[0].formula, {"b": False}) and not evaluate(blasted.env_init[0].formula, {"b": True})


@pytest.mark.parametrize(
    "variable, compare, message",
    [
        (Variable("c", "sys", IntDomain(2, 8)), Compare("c", "<", 9), "9 is not in the domain of c"),
        (Variable("c", "sys", EnumDomain(("a", "b"))), Compare("c", "==", "z"), "'z' is not in the domain of c"),
        (Variable("c", "sys", IntDomain(0, 3)), Var("c"), "c is not boolean"),
        (Variable("c", "sys", IntDomain(0, 3)), Compare("nope", "==", 1), "unknown variable nope"),
        (Variable("c", "sys", BoolDomain()), Compare("c", "<", True), "c is boolean"),
    ],
)
def test_bad_comparisons_name_the_clause(variable, compare, message):
    spec = spec_with(variable, sys_safety=(Clause(compare, HERE, "the rule"),))
    with pytest.raises(SemplanError) as info:
        bitblast(spec)
    (diag,) = info.value.diagnostics
    assert message in diag.message and "the rule" in diag.message and diag.span == HERE


def test_bit_name_clash_is_reported():
    spec = GR1Spec(variables=(Variable("x", "sys", IntDomain(0, 3)), Variable("x@1", "env")))
    with pytest.raises(SemplanError, match="name of a bit"):
        bitblast(spec)
